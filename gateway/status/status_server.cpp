#include "gateway/status/status_server.hpp"

#include "gateway/status/http_request.hpp"

#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <list>
#include <mutex>
#include <optional>
#include <vector>

namespace hrr::gateway {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

namespace {
constexpr std::size_t max_connections = 64;
constexpr auto io_timeout = std::chrono::seconds(10);
}  // namespace

namespace {
class HttpSession;
}

struct StatusServer::State : std::enable_shared_from_this<StatusServer::State> {
    tcp::acceptor acceptor;
    Handler handle;
    std::atomic<std::size_t> connections{0};
    bool stopped = false;
    // Every open connection (each leaves when it ends), so that a full endpoint can make room: slow
    // clients holding every connection (slowloris, or never reading their answers) must not lock
    // the operator out.
    std::mutex sessions_mutex;
    std::list<std::weak_ptr<HttpSession>> sessions;
    std::atomic<std::uint64_t> evicted{0};
    State(asio::io_context& io, Handler h) : acceptor(io), handle(std::move(h)) {}
    void accept();
    bool evict_the_longest_waiting();
};

namespace {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
public:
    HttpSession(tcp::socket socket, std::shared_ptr<StatusServer::State> server) : stream_(std::move(socket)), server_(std::move(server)) {}
    ~HttpSession() {
        {
            std::lock_guard lock(server_->sessions_mutex);
            server_->sessions.erase(registered_);
        }
        --server_->connections;
    }
    void start(std::list<std::weak_ptr<HttpSession>>::iterator registered) {
        registered_ = registered;
        beast::error_code ec;
        const auto remote = stream_.socket().remote_endpoint(ec);
        if (!ec) peer_ = remote.address().to_string();
        read();
    }
    // Since when it has been in its present phase (waiting for a request, or writing an answer):
    // a full endpoint closes the one in its phase longest, reading or writing, so that neither slow
    // senders nor slow readers can hold every connection. nullopt once it is being closed.
    std::optional<std::int64_t> phase_since_ns() const {
        if (evicted_) return std::nullopt;
        return phase_since_ns_.load();
    }
    // From any thread: closes the connection on its own strand; a read that completes before that
    // is not answered (see on_read), so no answer is cut off half way.
    void evict() {
        evicted_ = true;
        asio::post(stream_.get_executor(), [self = shared_from_this()] {
            beast::error_code ignored;
            self->stream_.socket().close(ignored);
        });
    }

private:
    static std::int64_t now_ns() { return std::chrono::steady_clock::now().time_since_epoch().count(); }
    void read() {
        phase_since_ns_ = now_ns();
        parser_.emplace();
        limit_request(*parser_);
        stream_.expires_after(io_timeout);
        http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
    }
    void on_read(beast::error_code ec) {
        if (evicted_) return close();
        if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == asio::error::operation_aborted) return close();
        if (ec) return send(refusal(ec), false);
        auto& request = parser_->get();
        HttpRequest r = http_request_of(request, peer_);
        HttpReply reply;
        try {
            reply = server_->handle(r);
        } catch (const std::exception& e) {  // a fault of one answer never ends the io thread (and the link with it)
            // The path alone: a query may hold the token (GET /?token=), which no log line may show.
            spdlog::error("status endpoint: {} {}: {}", r.method, r.target.substr(0, std::min<std::size_t>(r.target.find('?'), 200)), e.what());
            reply = HttpReply{500, "text/plain", "internal error\n", {}};
        }
        send(std::move(reply), request.keep_alive());
    }
    void send(HttpReply r, bool keep_alive) {
        auto response = std::make_shared<http::response<http::string_body>>(http::status(r.status), 11);
        response->set(http::field::server, "hrr-gateway");
        response->set(http::field::content_type, r.content_type);
        response->set(http::field::cache_control, "no-store");
        for (auto& [field, value] : r.headers) response->set(field, std::move(value));
        response->keep_alive(keep_alive);
        response->body() = std::move(r.body);
        response->prepare_payload();
        phase_since_ns_ = now_ns();
        stream_.expires_after(io_timeout);
        http::async_write(stream_, *response, [self = shared_from_this(), response](beast::error_code ec, std::size_t) {
            if (ec || !response->keep_alive()) return self->close();
            self->read();
        });
    }
    void close() {
        beast::error_code ignored;
        stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    }

    beast::tcp_stream stream_;
    beast::flat_buffer buffer_{max_request_header_bytes};
    std::optional<HttpRequestParser> parser_;
    std::shared_ptr<StatusServer::State> server_;
    std::atomic<std::int64_t> phase_since_ns_{0};
    std::atomic<bool> evicted_{false};
    std::list<std::weak_ptr<HttpSession>>::iterator registered_;
    std::string peer_;
};

}  // namespace

void StatusServer::State::accept() {
    acceptor.async_accept(asio::make_strand(acceptor.get_executor()), [self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
        if (self->stopped || ec == asio::error::operation_aborted) return;
        if (!ec) {
            if (self->connections.load() >= max_connections && !self->evict_the_longest_waiting()) {
                beast::error_code ignored;
                socket.close(ignored);  // every connection is busy answering; the link is not disturbed
            } else {
                ++self->connections;
                auto session = std::make_shared<HttpSession>(std::move(socket), self);
                std::list<std::weak_ptr<HttpSession>>::iterator registered;
                {
                    std::lock_guard lock(self->sessions_mutex);
                    registered = self->sessions.insert(self->sessions.end(), session);
                }
                session->start(registered);  // the session leaves the list when it ends
            }
        }
        self->accept();
    });
}

bool StatusServer::State::evict_the_longest_waiting() {
    std::vector<std::weak_ptr<HttpSession>> open;
    {
        std::lock_guard lock(sessions_mutex);
        open.assign(sessions.begin(), sessions.end());
    }
    // Outside the lock: a session whose last owner is released here leaves the list itself.
    std::shared_ptr<HttpSession> oldest;
    std::int64_t since = 0;
    for (const auto& w : open)
        if (auto s = w.lock())
            if (const auto t = s->phase_since_ns(); t && (!oldest || *t < since)) oldest = std::move(s), since = *t;
    if (!oldest) return false;
    oldest->evict();
    if (++evicted % 100 == 1)
        spdlog::warn("status endpoint: all {} connections taken: closing the one longest in its request or answer ({} so far)", max_connections, evicted.load());
    return true;
}

StatusServer::StatusServer(asio::io_context& io, const HostPort& where, Handler handle) : state_(std::make_shared<State>(io, std::move(handle))) {
    tcp::resolver resolver(io);
    const tcp::endpoint endpoint = *resolver.resolve(where.host, std::to_string(where.port), tcp::resolver::passive).begin();
    state_->acceptor.open(endpoint.protocol());
    state_->acceptor.set_option(tcp::acceptor::reuse_address(true));
    state_->acceptor.bind(endpoint);
    state_->acceptor.listen();
}

StatusServer::~StatusServer() { stop(); }

void StatusServer::start() { state_->accept(); }

void StatusServer::stop() {
    state_->stopped = true;
    beast::error_code ignored;
    state_->acceptor.close(ignored);
}

std::uint16_t StatusServer::port() const { return state_->acceptor.local_endpoint().port(); }

}  // namespace hrr::gateway
