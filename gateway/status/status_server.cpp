#include "gateway/status/status_server.hpp"

#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <optional>

namespace hrr::gateway {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

namespace {
constexpr std::size_t max_connections = 64;
constexpr std::size_t max_header_bytes = 8192;
constexpr std::uint64_t max_body_bytes = 64 * 1024;
constexpr auto io_timeout = std::chrono::seconds(10);
}  // namespace

struct StatusServer::State : std::enable_shared_from_this<StatusServer::State> {
    tcp::acceptor acceptor;
    Handler handle;
    std::atomic<std::size_t> connections{0};
    bool stopped = false;
    State(asio::io_context& io, Handler h) : acceptor(io), handle(std::move(h)) {}
    void accept();
};

namespace {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
public:
    HttpSession(tcp::socket socket, std::shared_ptr<StatusServer::State> server) : stream_(std::move(socket)), server_(std::move(server)) {}
    ~HttpSession() { --server_->connections; }
    void start() { read(); }

private:
    void read() {
        parser_.emplace();
        parser_->header_limit(max_header_bytes);
        parser_->body_limit(max_body_bytes);
        stream_.expires_after(io_timeout);
        http::async_read(stream_, buffer_, *parser_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
    }
    void on_read(beast::error_code ec) {
        if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == asio::error::operation_aborted) return close();
        if (ec == http::error::body_limit || ec == http::error::header_limit) return reply(413, "request too large\n", false);
        if (ec) return reply(400, "malformed request: " + ec.message() + "\n", false);
        auto& request = parser_->get();
        HttpRequest r{std::string(request.method_string()), std::string(request.target()), std::move(request.body()),
                      std::string(request[http::field::authorization]), std::string(request[http::field::cookie]),
                      std::string(request[http::field::content_type])};
        HttpReply reply;
        try {
            reply = server_->handle(r);
        } catch (const std::exception& e) {  // a fault of one answer never ends the io thread (and the link with it)
            spdlog::error("status endpoint: {} {}: {}", r.method, r.target.substr(0, 200), e.what());
            reply = HttpReply{500, "text/plain", "internal error\n", {}};
        }
        send(std::move(reply), request.keep_alive());
    }
    void reply(unsigned status, std::string text, bool keep_alive) { send(HttpReply{status, "text/plain", std::move(text), {}}, keep_alive); }
    void send(HttpReply r, bool keep_alive) {
        auto response = std::make_shared<http::response<http::string_body>>(http::status(r.status), 11);
        response->set(http::field::server, "hrr-gateway");
        response->set(http::field::content_type, r.content_type);
        response->set(http::field::cache_control, "no-store");
        for (auto& [field, value] : r.headers) response->set(field, std::move(value));
        response->keep_alive(keep_alive);
        response->body() = std::move(r.body);
        response->prepare_payload();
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
    beast::flat_buffer buffer_{max_header_bytes};
    std::optional<http::request_parser<http::string_body>> parser_;
    std::shared_ptr<StatusServer::State> server_;
};

}  // namespace

void StatusServer::State::accept() {
    acceptor.async_accept(asio::make_strand(acceptor.get_executor()), [self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
        if (self->stopped || ec == asio::error::operation_aborted) return;
        if (!ec) {
            if (self->connections.load() >= max_connections) {
                beast::error_code ignored;
                socket.close(ignored);  // the endpoint is busy; the link is not disturbed
            } else {
                ++self->connections;
                std::make_shared<HttpSession>(std::move(socket), self)->start();
            }
        }
        self->accept();
    });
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
