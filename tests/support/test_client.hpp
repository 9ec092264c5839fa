#pragma once
// A display-side client of the tests' own, over our Session (TCP or TLS):
// it collects and decodes frames and keeps every other message, and each
// wait is bounded, so a test that goes wrong fails instead of hanging.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "protocol/codec/frame_decoder.hpp"
#include "protocol/session.hpp"

namespace hrr::test {

using namespace hrr::protocol;
namespace asio = boost::asio;
using namespace std::chrono_literals;

constexpr auto patience = std::chrono::seconds(20);

struct ClientOptions {
    std::chrono::milliseconds ping{0};
    std::uint32_t max_payload = default_max_payload;
    std::shared_ptr<asio::ssl::context> tls;
};

struct Frame {
    FrameBegin begin;
    std::vector<Tile> tiles;
    FrameEnd end;
    std::map<std::uint16_t, std::pair<Image<Rgba8>, Image<float>>> images;
};

// A client that collects frames (decoded), and every other message.
class TestClient {
public:
    TestClient(asio::io_context& io, std::uint16_t port, std::vector<Message> after_hello, ClientOptions options = {})
        : pool_(2) {
        asio::ip::tcp::socket socket(io);
        socket.connect({asio::ip::make_address("127.0.0.1"), port});
        SessionOptions o;
        o.hello = Hello{Role::client, 1, 1, all_codecs_mask, options.max_payload, "test-client"};
        o.ping_interval = options.ping;
        session_ = Session::create(std::move(socket), options.tls, false, o);
        session_->on_message([this, after_hello](Session& s, Message&& m) {
            if (std::holds_alternative<Hello>(m))
                for (const auto& msg : after_hello) s.send(msg);
            on_message(std::move(m));
        });
        session_->on_closed([this](Session&, const CloseReason& why) {
            std::lock_guard lock(mutex_);
            closed_ = why;
            changed_.notify_all();
        });
        session_->start();
    }
    // Waits until the session has closed: after its close handler, it calls nothing of ours.
    ~TestClient() {
        session_->close();
        wait_closed();
    }

    void send(Message m) { session_->send(std::move(m)); }
    bool wait_frames(std::size_t n) {
        std::unique_lock lock(mutex_);
        return changed_.wait_for(lock, patience, [&] { return frames_.size() >= n || closed_; }) && frames_.size() >= n;
    }
    std::optional<CloseReason> wait_closed() {
        std::unique_lock lock(mutex_);
        changed_.wait_for(lock, patience, [&] { return closed_.has_value(); });
        return closed_;
    }
    // The first message of type T that satisfies `wanted`, waiting for it (bounded).
    template <class T>
    std::optional<T> wait_for(std::function<bool(const T&)> wanted = [](const T&) { return true; }) {
        std::unique_lock lock(mutex_);
        std::optional<T> found;
        changed_.wait_for(lock, patience, [&] {
            for (const auto& m : others_)
                if (auto* t = std::get_if<T>(&m); t && wanted(*t)) {
                    found = *t;
                    break;
                }
            return found.has_value() || closed_;
        });
        return found;
    }
    SessionCounters counters() const { return session_->counters(); }
    std::vector<Frame> frames() {
        std::lock_guard lock(mutex_);
        return frames_;
    }

private:
    void on_message(Message&& m) {
        std::lock_guard lock(mutex_);
        if (auto* b = std::get_if<FrameBegin>(&m)) {
            current_ = Frame{*b, {}, {}, {}};
        } else if (auto* t = std::get_if<Tile>(&m)) {
            current_->tiles.push_back(std::move(*t));
        } else if (auto* e = std::get_if<FrameEnd>(&m)) {
            current_->end = *e;
            std::map<std::uint16_t, codec::ViewTarget> targets;
            for (const FrameView& v : current_->begin.views) {
                auto& [color, depth] = current_->images[v.spec.view_id];
                color = Image<Rgba8>(v.spec.width, v.spec.height);
                depth = Image<float>(v.spec.width, v.spec.height, -1.0f);
                targets[v.spec.view_id] = codec::ViewTarget{color.view(), depth.view(), v.spec.depth_convention, codec::to_rgba8(v.background)};
            }
            const auto error = codec::decode_tiles(pool_, current_->tiles, [&](std::uint16_t id) { return &targets.at(id); });
            EXPECT_FALSE(error) << error->text;
            frames_.push_back(std::move(*current_));
            current_.reset();
        } else {
            others_.push_back(std::move(m));
        }
        changed_.notify_all();
    }

    ThreadPool pool_;
    std::shared_ptr<Session> session_;
    std::mutex mutex_;
    std::condition_variable changed_;
    std::optional<Frame> current_;
    std::vector<Frame> frames_;
    std::vector<Message> others_;
    std::optional<CloseReason> closed_;
};


}  // namespace hrr::test
