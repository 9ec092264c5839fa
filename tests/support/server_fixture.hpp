#pragma once
// A render server on a loopback port, serving a small scene of quads whose
// depth and lighting the tests can compute by hand, and the views to look at it.
#include <gtest/gtest.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <cmath>
#include <memory>
#include <thread>

#include "common/math/camera.hpp"
#include "protocol/endpoint.hpp"
#include "remote/server/render_server.hpp"
#include "remote/server/scene_renderer.hpp"

namespace hrr::test {

using namespace hrr::protocol;
using namespace hrr::remote;
namespace asio = boost::asio;

inline TriangleMesh quad(const std::string& name, float z, float half, float tilt_degrees = 0) {
    const float c = std::cos(tilt_degrees * float(M_PI) / 180), s = std::sin(tilt_degrees * float(M_PI) / 180);
    // Tilted about the vertical axis through (0, 0, z).
    auto p = [&](float x, float y) { return std::array<float, 3>{x * c, y, z - x * s}; };
    return TriangleMesh{name, {p(-half, -half), p(half, -half), p(half, half), p(-half, half)}, {{0, 1, 2}, {0, 2, 3}}};
}

// A server on a loopback port with a scene of two variants: "near" (a small
// facing quad at z = -4, and a part tilted by 60° beside it) and "far" (a big quad at z = -8).
struct ServerFixture : ::testing::Test {
    asio::io_context io;
    asio::executor_work_guard<asio::io_context::executor_type> guard = asio::make_work_guard(io);
    ThreadPool scene_pool{2};
    std::unique_ptr<SceneRenderer> scene;
    std::unique_ptr<RenderServer> server;
    std::shared_ptr<Listener> listener;
    std::thread io_thread;
    // A test's own fixture may change these in its constructor, before SetUp().
    ServerOptions options = default_options();
    std::shared_ptr<asio::ssl::context> tls;

    static ServerOptions default_options() {
        ServerOptions o;
        o.threads = 2;
        o.background = {0.2f, 0.4f, 0.6f, 1.0f};
        return o;
    }

    void SetUp() override {
        // "near" also turns by 60° about the vertical axis at timestep 1: the same part, lit at another angle.
        scene = std::make_unique<SceneRenderer>(std::vector<TriangleMesh>{quad("near", -4, 0.5f), quad("tilted", -4, 0.5f, 60), quad("far", -8, 50)},
                                                std::vector<TurningPart>{{{0}, {0, 0, -4}, {0, 1, 0}, 60}}, 2, scene_pool);
        server = std::make_unique<RenderServer>(*scene, options);
        listener = std::make_shared<Listener>(io, HostPort{"127.0.0.1", 0}, [this](asio::ip::tcp::socket s) { server->serve(std::move(s), true, tls); });
        listener->start();
        io_thread = std::thread([this] { io.run(); });
    }
    void TearDown() override {
        server->stop();
        asio::post(io, [this] { listener->stop(); });
        guard.reset();
        io_thread.join();
    }
    std::uint16_t port() const { return listener->port(); }
};

inline ViewSpec centred_view(std::uint16_t id, int size, DepthConvention c, DepthRange r, double n, double f) {
    ViewSpec v;
    v.view_id = id;
    v.width = v.height = static_cast<std::uint16_t>(size);
    v.depth_convention = c;
    v.depth_range = r;
    v.projection = math::with_depth_mapping(math::perspective(30, 1, n, f), c == DepthConvention::reversed, r == DepthRange::zero_to_one);
    return v;
}

}  // namespace hrr::test
