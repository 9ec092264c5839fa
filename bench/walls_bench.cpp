// walls_bench: what a CAVE's walls show while the head moves before the next frame (issue 28), each wall
// judged against an independent render of the pose it is shown for. The cluster config's views are
// planned and ray-cast for one head pose (the reference renderer, the server's default scene: the
// motorbike), then every screen is reprojected for a moved head as its node does (CpuEyeReprojection:
// `screens`, the screen's own view; cube layouts, every face) and compared with a render of the moved
// pose's own screen view. A hole is a pixel where the truth has surface and the reprojection none; rim
// holes are those within 10 % of the screen's width or height of its edge, the others interior.
//
// guard_band: views.guard_band 0, 0.025, 0.05, 0.1 against the remote pixels each costs, for a walk at
//   0.5 m/s and 100 or 250 ms between a request and its frame (5 and 12.5 cm), in four directions on the
//   floor (left, right, forward, back), `adaptive`; the mean over directions and the worst.
// stalled: the remote stalled and the head moved 8 cm, in six directions (the three axes, both ways), at
//   the config's guard band, for every method and for `screens` (each wall from its own view, and from every
//   wall's) and `cubemap1+4/4` (faces of 1600², 960² and 480²): each screen's rim and interior holes, the
//   worst direction (issue 28's "no screen more than 2 %"), and the draw's time per wall.
// hole_filling: what each step removes (hole_fill.hpp), per method, for head moves of 1, 5 and 10 cm on the
//   floor in the four directions: `screens` without and with the guard band, then with the frame before filling
//   holes (rendered 10 cm away: a walk at 0.5 m/s and the remote at 5 Hz; behind when the walk goes on, beside
//   when it has just turned 90°), and `cubemap1+4/4` (each wall drawn from every face) without and with it.
//   Mean rim and interior holes over walls × directions, the worst of either, the share of the truth's
//   background the wall shows surface on (what a fill put where nothing is), and the draw's time per wall (one
//   eye draws every wall, as a node's does: warm buffers).
// walk: the live system in time (walk_rows): the head walking at 0.5 m/s, turning back every 0.6 m, the remote
//   at 5 frames/s with 250 ms from request to frame; each wall's rim and interior holes over the walk, mean and
//   p95, for `screens` and `cubemap1+4/4`, without and with the frame before filling holes.
// prediction: tracking.predict_ms on a scripted walk (0.5 m/s on a circle of 0.5 m radius, the head turning
//   with the walk, a 2 cm gait bob at 2 Hz, sampled at 60 Hz with 0.2 mm of tracker noise): the distance
//   and angle between the pose a tick uses and the true pose when its picture is shown L ms later, with the
//   newest sample (no prediction) and with predict_ms = L, for L of 10 to 50 ms; mean and p95 over 20 s.
//
// usage: walls_bench CONFIG (the demo's: config/demo-cave.json). JSON on stdout.
#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "common/concurrency/thread_pool.hpp"
#include "common/config/config_loader.hpp"
#include "displaynode/reproject/eye_reprojection.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "remote/server/scene_renderer.hpp"
#include "views/head_pose.hpp"
#include "views/pose_prediction.hpp"
#include "views/view_planner.hpp"

using namespace hrr;

namespace {

struct Holes {
    int screen = -1;               // index into config.screens (both eyes of a stereo screen count as one)
    double rim = 0, interior = 0;  // of the truth's surface pixels in each part
    double spurious = 0;           // of the truth's background pixels, those the wall shows surface on
};

struct Walls {
    config::ClusterConfig config;
    remote::SceneRenderer& scene;
    ThreadPool& pool;
    // One eye for every draw, as a node has: its buffers warm after the first, so that the times are a node's.
    mutable std::shared_ptr<displaynode::CpuEyeReprojection> drawing{};

    void render(const protocol::ViewSpec& spec, Image<Rgba8>& color, Image<float>& depth) const {
        color = Image<Rgba8>(spec.width, spec.height);
        depth = Image<float>(spec.width, spec.height);
        scene.render(spec, 0, {}, {0, 0, 0, 0}, color.view(), depth.view());
    }

    // The frame the remote renders for `head` with `layout` and `band`.
    std::vector<displaynode::DecodedView> frame(const views::HeadPose& head, config::Layout layout, double band, int face_size = 0) const {
        config::ClusterConfig c = config;
        c.views.layout = layout;
        c.views.guard_band = band;
        if (face_size > 0) c.views.face_size = face_size;
        std::vector<displaynode::DecodedView> views;
        for (const views::PlannedView& v : views::plan_views(c, head).views) {
            displaynode::DecodedView d;
            d.view.spec = v.spec;
            render(v.spec, d.color, d.depth);
            views.push_back(std::move(d));
        }
        return views;
    }

    // What the moved head's own screen views show: the eyes planned for it and their ray-cast images.
    struct Truth {
        std::vector<views::PlannedView> eyes;
        std::vector<Image<Rgba8>> color;
        std::vector<Image<float>> depth;
    };
    Truth truth_at(const views::HeadPose& moved) const {
        config::ClusterConfig screens = config;
        screens.views.layout = config::Layout::screens;
        screens.views.guard_band = 0;  // what a screen shows
        Truth t;
        t.eyes = views::plan_views(screens, moved).views;
        for (const views::PlannedView& eye : t.eyes) {
            t.color.emplace_back();
            t.depth.emplace_back();
            render(eye.spec, t.color.back(), t.depth.back());
        }
        return t;
    }

    // Every screen of `frame` reprojected for the truth's head as its node draws it, the holes filled from
    // `older` where given (the frame before, as the node keeps it), against the truth. `draw_ms`: the draws' times.
    std::vector<Holes> judge(const std::vector<displaynode::DecodedView>& frame, bool screen_views, const Truth& truth, displaynode::Splat splat,
                             const std::vector<displaynode::DecodedView>* older = nullptr, std::vector<double>* draw_ms = nullptr) const {
        if (!drawing) drawing = std::make_shared<displaynode::CpuEyeReprojection>(pool);
        displaynode::CpuEyeReprojection& reprojection = *drawing;
        std::vector<Holes> out;
        auto views_of = [&](const std::vector<displaynode::DecodedView>& f, std::uint16_t view_id) {
            std::vector<const displaynode::DecodedView*> drawn;
            for (const auto& v : f)
                if (!screen_views || v.view.spec.view_id == view_id) drawn.push_back(&v);
            return drawn;
        };
        for (std::size_t i = 0; i < truth.eyes.size(); ++i) {
            const views::PlannedView& eye = truth.eyes[i];
            Image<Rgba8> color(eye.spec.width, eye.spec.height);
            Image<float> depth(eye.spec.width, eye.spec.height);
            const auto drawn = views_of(frame, eye.spec.view_id);
            const auto filling = older ? views_of(*older, eye.spec.view_id) : std::vector<const displaynode::DecodedView*>{};
            displaynode::ReprojectionTarget target{color.view(), depth.view(), eye.spec};
            const auto start = std::chrono::steady_clock::now();
            reprojection.draw({nullptr, drawn, splat, Rgba8{0, 0, 0, 255}, nullptr, {}, std::nullopt, filling}, target);
            if (draw_ms) draw_ms->push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
            const int w = eye.spec.width, h = eye.spec.height, rim_x = w / 10, rim_y = h / 10;
            std::size_t surface[2] = {0, 0}, holes[2] = {0, 0}, empty = 0, spurious = 0;
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    if (protocol::codec::is_background(truth.depth[i].at(x, y), eye.spec.depth_convention)) {
                        ++empty;
                        spurious += !protocol::codec::is_background(depth.at(x, y), eye.spec.depth_convention);
                        continue;
                    }
                    const int part = x < rim_x || x >= w - rim_x || y < rim_y || y >= h - rim_y ? 0 : 1;
                    ++surface[part];
                    holes[part] += protocol::codec::is_background(depth.at(x, y), eye.spec.depth_convention);
                }
            out.push_back({eye.screen, surface[0] ? double(holes[0]) / double(surface[0]) : 0.0,
                           surface[1] ? double(holes[1]) / double(surface[1]) : 0.0, empty ? double(spurious) / double(empty) : 0.0});
        }
        return out;
    }
};

views::HeadPose moved_by(const views::HeadPose& head, const math::Vec3& by) {
    return {math::multiply(math::translation(by[0], by[1], by[2]), head.head_to_room)};
}

std::uint64_t pixels_of(const std::vector<displaynode::DecodedView>& frame) {
    std::uint64_t n = 0;
    for (const auto& v : frame) n += std::uint64_t(v.view.spec.width) * v.view.spec.height;
    return n;
}

// The worst of each screen's views (a stereo screen's two eyes; a screen behind the eye has none).
std::vector<Holes> worst_by_screen(const std::vector<Holes>& holes, std::vector<Holes> into) {
    for (const Holes& h : holes) {
        Holes& w = into[std::size_t(h.screen)];
        w = {h.screen, std::max(w.rim, h.rim), std::max(w.interior, h.interior)};
    }
    return into;
}

std::string holes_json(const std::vector<Holes>& by_screen, const config::ClusterConfig& c) {
    std::string s = "[";
    for (const Holes& h : by_screen) {
        if (h.screen < 0) continue;  // no view of it was drawn
        char text[160];
        std::snprintf(text, sizeof text, "%s{\"screen\": \"%s\", \"rim\": %.5f, \"interior\": %.5f}", s.size() > 1 ? ", " : "",
                      c.screens[std::size_t(h.screen)].name.c_str(), h.rim, h.interior);
        s += text;
    }
    return s + "]";
}

// The scripted walk of the prediction rows: the head's pose at `t` seconds.
math::Mat4 walk_at(double t) {
    const double radius = 0.5, speed = 0.5, omega = speed / radius;
    const double x = radius * std::sin(omega * t), z = radius * (1 - std::cos(omega * t));
    const double bob = 0.02 * std::sin(2 * M_PI * 2 * t);
    const double yaw = -omega * t * 180 / M_PI;  // facing along the walk
    return math::multiply(math::translation(x, 1.6 + bob, z), math::rotation_about({0, 0, 0}, {0, 1, 0}, yaw));
}

struct PoseError {
    double mm = 0, deg = 0;
};

PoseError error_between(const math::Mat4& a, const math::Mat4& b) {
    const double dx = math::at(a, 0, 3) - math::at(b, 0, 3), dy = math::at(a, 1, 3) - math::at(b, 1, 3), dz = math::at(a, 2, 3) - math::at(b, 2, 3);
    double trace = 0;  // of Ra · Rbᵀ
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) trace += math::at(a, i, k) * math::at(b, i, k);
    const double angle = std::acos(std::clamp((trace - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
    return {1000 * std::sqrt(dx * dx + dy * dy + dz * dz), angle};
}

std::string spread_json(std::vector<double> v, int decimals = 3) {
    std::sort(v.begin(), v.end());
    double mean = 0;
    for (double x : v) mean += x;
    mean /= double(v.size());
    char text[96];
    std::snprintf(text, sizeof text, "{\"mean\": %.*f, \"p95\": %.*f}", decimals, mean, decimals, v[std::size_t(0.95 * double(v.size() - 1))]);
    return text;
}

std::string prediction_rows() {
    using Clock = views::PosePredictor::Clock;
    std::string s = "[";
    std::mt19937 noise_source(7);
    std::normal_distribution<double> noise(0, 0.0002);
    for (int latency_ms : {10, 20, 30, 40, 50}) {
        views::PosePredictor predictor;
        std::vector<double> plain_mm, plain_deg, predicted_mm, predicted_deg;
        const double rate = 60, seconds = 20;
        for (int i = 0; i < int(rate * seconds); ++i) {
            const double t = i / rate;
            math::Mat4 sample = walk_at(t);
            for (int k = 0; k < 3; ++k) math::at(sample, k, 3) += noise(noise_source);
            const Clock::time_point at{std::chrono::nanoseconds(std::int64_t(t * 1e9))};
            predictor.add(at, sample);
            if (t < 0.1) continue;  // the window filled
            const math::Mat4 truth = walk_at(t + latency_ms / 1000.0);
            const PoseError plain = error_between(sample, truth);
            const auto ahead = predictor.at(at + std::chrono::milliseconds(latency_ms));
            const PoseError predicted = error_between(ahead ? *ahead : sample, truth);
            plain_mm.push_back(plain.mm), plain_deg.push_back(plain.deg);
            predicted_mm.push_back(predicted.mm), predicted_deg.push_back(predicted.deg);
        }
        char text[512];
        std::snprintf(text, sizeof text, "%s\n  {\"latency_ms\": %d, \"without\": {\"mm\": %s, \"deg\": %s}, \"with\": {\"mm\": %s, \"deg\": %s}}",
                      latency_ms == 10 ? "" : ",", latency_ms, spread_json(plain_mm).c_str(), spread_json(plain_deg).c_str(),
                      spread_json(predicted_mm).c_str(), spread_json(predicted_deg).c_str());
        s += text;
    }
    return s + "]";
}

const char* splat_name(displaynode::Splat s);

// The walk of the timeline rows: from the head's place, 0.5 m/s along x, turning back 0.3 m either side of it.
views::HeadPose walking_at(const views::HeadPose& head, double t) {
    const double speed = 0.5, reach = 0.3, lap = 4 * reach / speed;  // there and back, 2.4 s
    const double phase = std::fmod(t, lap) * speed;                    // metres into the lap
    const double x = phase < reach ? phase : phase < 3 * reach ? 2 * reach - phase : phase - 4 * reach;
    return moved_by(head, {x, 0, 0});
}

// The live system in time, its pixels as the nodes draw them: the head walks (walking_at), the remote renders
// 5 frames/s, each for the head when it was requested and there 250 ms later (200 ms to render, 50 to
// arrive); a node shows the newest frame there, the one before it kept to fill holes. Sampled at 10 Hz over
// two laps, after the first two frames: each wall against a render of the walking head's true pose then.
std::string walk_rows(const Walls& walls, const views::HeadPose& head) {
    const double frame_s = 0.2, latency_s = 0.25, sample_s = 0.1, seconds = 4.8;
    std::vector<double> samples;
    for (double t = 2 * frame_s + latency_s; t < seconds; t += sample_s) samples.push_back(t);
    std::vector<Walls::Truth> truths;
    for (double t : samples) truths.push_back(walls.truth_at(walking_at(head, t)));
    struct Way {
        const char* name;
        config::Layout layout;
        double band;
        bool fill;
    };
    const double band = walls.config.views.guard_band;
    const Way ways[] = {{"screens, no guard band", config::Layout::screens, 0.0, false},
                        {"screens, guard band", config::Layout::screens, band, false},
                        {"screens, guard band, frame before", config::Layout::screens, band, true},
                        {"cubemap1+4/4", config::Layout::cubemap1_4_4, 0.0, false},
                        {"cubemap1+4/4, frame before", config::Layout::cubemap1_4_4, 0.0, true}};
    std::string out = "{\"frame_s\": 0.2, \"latency_s\": 0.25, \"speed_m_s\": 0.5, \"samples\": " + std::to_string(samples.size()) + ", \"rows\": [";
    bool first = true;
    for (const Way& way : ways) {
        std::vector<std::vector<displaynode::DecodedView>> frames;  // frame k requested at k · frame_s
        for (int k = 0; frame_s * k < seconds; ++k) frames.push_back(walls.frame(walking_at(head, frame_s * k), way.layout, way.band));
        for (displaynode::Splat splat : {displaynode::Splat::adaptive, displaynode::Splat::mesh}) {
            std::vector<std::vector<double>> rim(walls.config.screens.size()), interior(walls.config.screens.size());
            for (std::size_t i = 0; i < samples.size(); ++i) {
                const int newest = int(std::floor((samples[i] - latency_s) / frame_s + 1e-9));
                const auto* older = way.fill && newest > 0 ? &frames[std::size_t(newest - 1)] : nullptr;
                const bool own_view_only = way.layout == config::Layout::screens;
                for (const Holes& h : worst_by_screen(walls.judge(frames[std::size_t(newest)], own_view_only, truths[i], splat, older),
                                                      std::vector<Holes>(walls.config.screens.size()))) {
                    if (h.screen < 0) continue;
                    rim[std::size_t(h.screen)].push_back(h.rim);
                    interior[std::size_t(h.screen)].push_back(h.interior);
                }
            }
            std::string screens = "[";
            for (std::size_t k = 0; k < rim.size(); ++k) {
                if (rim[k].empty()) continue;
                screens += (screens.size() > 1 ? ", " : "") + std::string("{\"screen\": \"") + walls.config.screens[k].name + "\", \"rim\": " +
                           spread_json(rim[k], 5) + ", \"interior\": " + spread_json(interior[k], 5) + "}";
            }
            char head_text[160];
            std::snprintf(head_text, sizeof head_text, "%s\n  {\"way\": \"%s\", \"method\": \"%s\", \"remote_pixels\": %llu, \"screens\": ", first ? "" : ",",
                          way.name, splat_name(splat), (unsigned long long)pixels_of(frames.front()));
            out += head_text + screens + "]}";
            first = false;
            std::fprintf(stderr, "walk: %s, %s\n", way.name, splat_name(splat));
        }
    }
    return out + "]}";
}

const char* splat_name(displaynode::Splat s) {
    switch (s) {
        case displaynode::Splat::point: return "points";
        case displaynode::Splat::adaptive: return "adaptive";
        case displaynode::Splat::mesh: return "mesh";
        case displaynode::Splat::mesh_holes: return "mesh-holes";
    }
    return "?";
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: walls_bench CONFIG\n");
        return 2;
    }
    int code = 0;
    const auto config = config::load_or_report(argv[1], "walls_bench", code);
    if (!config) return code;
    ThreadPool pool(0);
    auto scene = remote::make_renderer(remote::load_scene({}), pool);
    const Walls walls{*config, *scene, pool};
    const views::HeadPose head = views::static_head(config->tracking);
    std::printf("{\"config\": \"%s\", \"head\": [%.3f, %.3f, %.3f], \"screens\": %zu,\n \"guard_band\": [", config->name.c_str(),
                math::at(head.head_to_room, 0, 3), math::at(head.head_to_room, 1, 3), math::at(head.head_to_room, 2, 3), config->screens.size());
    const std::vector<math::Vec3> walking{{-1, 0, 0}, {1, 0, 0}, {0, 0, -1}, {0, 0, 1}};
    auto scaled = [](const math::Vec3& d, double metres) { return math::Vec3{d[0] * metres, d[1] * metres, d[2] * metres}; };
    std::map<std::pair<int, std::size_t>, Walls::Truth> walked;  // by latency and direction
    for (int latency_ms : {100, 250})
        for (std::size_t i = 0; i < walking.size(); ++i)
            walked[{latency_ms, i}] = walls.truth_at(moved_by(head, scaled(walking[i], 0.5 * latency_ms / 1000.0)));
    bool first = true;
    for (double band : {0.0, 0.025, 0.05, 0.1}) {
        const auto frame = walls.frame(head, config::Layout::screens, band);
        config::ClusterConfig c = *config;
        c.views.guard_band = band;
        const views::GuardBandCost cost = views::guard_band_cost(c);
        for (int latency_ms : {100, 250}) {
            const double metres = 0.5 * latency_ms / 1000.0;
            double rim_mean = 0, interior_mean = 0, rim_worst = 0, interior_worst = 0;
            std::size_t n = 0;
            for (std::size_t i = 0; i < walking.size(); ++i) {
                for (const Holes& h : walls.judge(frame, true, walked.at({latency_ms, i}), displaynode::Splat::adaptive)) {
                    rim_mean += h.rim, interior_mean += h.interior, ++n;
                    rim_worst = std::max(rim_worst, h.rim), interior_worst = std::max(interior_worst, h.interior);
                }
            }
            std::printf("%s\n  {\"band\": %.3f, \"latency_ms\": %d, \"moved_m\": %.4f, \"remote_pixels\": %llu, \"screen_pixels\": %llu, "
                        "\"rim\": {\"mean\": %.5f, \"worst\": %.5f}, \"interior\": {\"mean\": %.5f, \"worst\": %.5f}}",
                        first ? "" : ",", band, latency_ms, metres, (unsigned long long)pixels_of(frame), (unsigned long long)cost.screen_pixels,
                        rim_mean / double(n), rim_worst, interior_mean / double(n), interior_worst);
            first = false;
            std::fflush(stdout);
        }
    }
    std::printf("],\n \"stalled\": [");
    first = true;
    const std::vector<math::Vec3> axes{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    const Walls::Truth unmoved_truth = walls.truth_at(head);
    std::vector<Walls::Truth> stalled_truths;
    for (const math::Vec3& d : axes) stalled_truths.push_back(walls.truth_at(moved_by(head, scaled(d, 0.08))));
    // "screens+neighbours": the screens layout's frame, each screen drawn from every view of it (as cube layouts are).
    struct StalledLayout {
        const char* name;
        config::Layout layout;
        bool own_view_only;
        int face_size;  // 0: the config's
    };
    const StalledLayout stalled_layouts[] = {{"screens", config::Layout::screens, true, 0},
                                             {"screens+neighbours", config::Layout::screens, false, 0},
                                             {"cubemap1+4/4", config::Layout::cubemap1_4_4, false, 0},
                                             {"cubemap1+4/4, 960² faces", config::Layout::cubemap1_4_4, false, 960},
                                             {"cubemap1+4/4, 480² faces", config::Layout::cubemap1_4_4, false, 480}};
    for (const StalledLayout& layout : stalled_layouts) {
        const auto frame = walls.frame(head, layout.layout, config->views.guard_band, layout.face_size);
        for (displaynode::Splat splat : {displaynode::Splat::point, displaynode::Splat::adaptive, displaynode::Splat::mesh, displaynode::Splat::mesh_holes}) {
            const std::vector<Holes> none(config->screens.size());
            const std::vector<Holes> unmoved = worst_by_screen(walls.judge(frame, layout.own_view_only, unmoved_truth, splat), none);
            std::vector<Holes> worst = none;
            std::vector<double> draw_ms;
            for (const Walls::Truth& truth : stalled_truths)
                worst = worst_by_screen(walls.judge(frame, layout.own_view_only, truth, splat, nullptr, &draw_ms), worst);
            std::sort(draw_ms.begin(), draw_ms.end());
            std::printf("%s\n  {\"layout\": \"%s\", \"method\": \"%s\", \"band\": %.3f, \"moved_m\": 0.08, \"remote_pixels\": %llu, \"worst_of_6_directions\": %s, "
                        "\"unmoved\": %s, \"draw_ms\": {\"min\": %.2f, \"median\": %.2f, \"max\": %.2f}}",
                        first ? "" : ",", layout.name, splat_name(splat), layout.layout == config::Layout::screens ? config->views.guard_band : 0.0,
                        (unsigned long long)pixels_of(frame), holes_json(worst, *config).c_str(), holes_json(unmoved, *config).c_str(), draw_ms.front(),
                        draw_ms[draw_ms.size() / 2], draw_ms.back());
            first = false;
            std::fflush(stdout);
        }
    }
    // What each step of hole filling removes, per method, for head moves of 1, 5 and 10 cm along the floor. The
    // frame before the newest was rendered 10 cm away (a walk at 0.5 m/s, the remote at 5 Hz): behind the head
    // when the walk goes on, to its side when it has just turned 90°.
    std::printf("],\n \"hole_filling\": [");
    first = true;
    const double frame_apart_m = 0.10;
    struct Step {
        const char* name;
        config::Layout layout;
        double band;
        int older;  // 0 none; 1 the walk goes on; 2 the walk turned
    };
    const double band = config->views.guard_band;
    const Step steps[] = {{"screens, no guard band", config::Layout::screens, 0.0, 0},
                          {"screens, guard band", config::Layout::screens, band, 0},
                          {"screens, guard band, frame before (walk goes on)", config::Layout::screens, band, 1},
                          {"screens, guard band, frame before (walk turned)", config::Layout::screens, band, 2},
                          {"cubemap1+4/4 (neighbouring faces)", config::Layout::cubemap1_4_4, 0.0, 0},
                          {"cubemap1+4/4, frame before (walk goes on)", config::Layout::cubemap1_4_4, 0.0, 1}};
    const double moves[] = {0.01, 0.05, 0.10};
    std::map<std::pair<std::size_t, std::size_t>, Walls::Truth> moved_truths;  // by move and direction
    for (std::size_t m = 0; m < std::size(moves); ++m)
        for (std::size_t i = 0; i < walking.size(); ++i) moved_truths[{m, i}] = walls.truth_at(moved_by(head, scaled(walking[i], moves[m])));
    for (const Step& step : steps) {
        const bool own_view_only = step.layout == config::Layout::screens;
        const auto newest = walls.frame(head, step.layout, step.band);
        std::vector<std::vector<displaynode::DecodedView>> older;  // by direction
        if (step.older)
            for (const math::Vec3& d : walking) {
                const math::Vec3 from = step.older == 1 ? math::Vec3{-d[0], 0, -d[2]} : math::Vec3{-d[2], 0, d[0]};
                older.push_back(walls.frame(moved_by(head, scaled(from, frame_apart_m)), step.layout, step.band));
            }
        for (displaynode::Splat splat : {displaynode::Splat::point, displaynode::Splat::adaptive, displaynode::Splat::mesh, displaynode::Splat::mesh_holes})
            for (std::size_t m = 0; m < std::size(moves); ++m) {
                double rim_mean = 0, interior_mean = 0, worst = 0, spurious_mean = 0;
                std::size_t n = 0;
                std::vector<double> draw_ms;
                for (std::size_t i = 0; i < walking.size(); ++i)
                    for (const Holes& h : walls.judge(newest, own_view_only, moved_truths.at({m, i}), splat, step.older ? &older[i] : nullptr, &draw_ms)) {
                        rim_mean += h.rim, interior_mean += h.interior, spurious_mean += h.spurious, ++n;
                        worst = std::max({worst, h.rim, h.interior});
                    }
                std::sort(draw_ms.begin(), draw_ms.end());
                std::printf("%s\n  {\"step\": \"%s\", \"method\": \"%s\", \"moved_m\": %.2f, \"remote_pixels\": %llu, \"rim_mean\": %.5f, "
                            "\"interior_mean\": %.5f, \"worst\": %.5f, \"spurious_mean\": %.5f, \"draw_ms\": {\"min\": %.2f, \"median\": %.2f, \"max\": %.2f, \"draws\": %zu}}",
                            first ? "" : ",", step.name, splat_name(splat), moves[m], (unsigned long long)pixels_of(newest), rim_mean / double(n),
                            interior_mean / double(n), worst, spurious_mean / double(n), draw_ms.front(), draw_ms[draw_ms.size() / 2], draw_ms.back(), draw_ms.size());
                first = false;
                std::fflush(stdout);
            }
    }
    std::printf("],\n \"walk\": %s", walk_rows(walls, head).c_str());
    std::printf(",\n \"prediction\": %s}\n", prediction_rows().c_str());
    return 0;
}
