// The GPU's reprojection against the CPU reference (displaynode/reproject/reprojection.hpp), on whatever OpenGL the
// machine has headless (llvmpipe in CI): the same views into the same targets, for every method, both
// depth conventions and ranges, poses that move, pitch, roll and turn the target, a depth edge and
// background. A pixel differs by any change of colour or over 1e-6 of its depth for points and adaptive
// (their colours are the source's, their depths the points' own): at most 3 pixels may, where a centre lands
// within rounding of a pixel's edge (one matrix on the GPU, a row's affine form on the CPU, both in double).
// Meshes interpolate, in float on the GPU and in double on the CPU, and GL's fill rule draws a pixel centre on
// a triangle's edge in one of its triangles (none at the mesh's lower or right rim) where the CPU's draws it in
// both: a difference is over 2 levels or 1e-5 of the depth, and at most 1 % of the pixels may. On llvmpipe:
// no pixel for points and adaptive; for meshes at most 1 of 25 600, but 63–68 for a move sideways, whose rows of
// pixel centres fall on the triangles' horizontal edges.
#include <gtest/gtest.h>

#include <cmath>

#include "common/math/camera.hpp"
#include "displaynode/reproject/eye_reprojection.hpp"
#include "displaynode/reproject/gl/gl_eye_reprojection.hpp"
#include "displaynode/reproject/gl/gl_reprojector.hpp"
#include "displaynode/reproject/screen_drawing.hpp"
#include "displaynode/reproject/gl/headless_gl.hpp"
#include "protocol/codec/depth_levels.hpp"
#include "tests/support/test_views.hpp"

using namespace hrr;
using namespace hrr::displaynode;
using namespace hrr::protocol;

namespace {

using test::camera;
using test::depth_at;

// A slanted surface with a nearer band across it (a depth edge), a margin of background, colours by pixel.
DecodedView scene(const ViewSpec& spec) {
    DecodedView v;
    v.view.spec = spec;
    const int n = spec.width;
    v.color = Image<Rgba8>(n, n, Rgba8{0, 0, 0, 255});
    v.depth = Image<float>(n, n, codec::far_depth(spec.depth_convention));
    for (int y = n / 16; y < n - n / 16; ++y)
        for (int x = n / 16; x < n - n / 16; ++x) {
            v.color.at(x, y) = Rgba8{std::uint8_t(x * 3), std::uint8_t(y * 5), std::uint8_t(x + 2 * y), 255};
            const double band = x > 2 * n / 5 && x < 3 * n / 5 ? -0.6 : 0.0;
            v.depth.at(x, y) = depth_at(spec, 2.0 + 0.4 * x / n + 0.13 * y / n + band);
        }
    return v;
}

ViewSpec posed(ViewSpec spec, const math::Vec3& eye, const math::Vec3& centre, const math::Vec3& up) {
    spec.view = math::look_at(eye, centre, up);
    return spec;
}

struct Difference {
    std::size_t pixels = 0, differ = 0, surface = 0;
};

// Pixels whose colour differs by more than `levels` in a channel, or whose depth by more than `relative`.
Difference compare(const Image<Rgba8>& color, const Image<float>& depth, const Image<Rgba8>& ref_color, const Image<float>& ref_depth,
                   float far, int levels, float relative) {
    Difference d;
    auto off = [&](std::uint8_t a, std::uint8_t b) { return std::abs(int(a) - int(b)) > levels; };
    for (int y = 0; y < color.height(); ++y)
        for (int x = 0; x < color.width(); ++x) {
            ++d.pixels;
            const float a = depth.at(x, y), b = ref_depth.at(x, y);
            const Rgba8 c = color.at(x, y), r = ref_color.at(x, y);
            d.surface += b != far;
            d.differ += off(c.r, r.r) || off(c.g, r.g) || off(c.b, r.b) || off(c.a, r.a) ||
                        std::abs(a - b) > relative * std::max(std::abs(a), std::abs(b));
        }
    return d;
}

}  // namespace

TEST(GlReprojection, EveryMethodDrawsWhatTheCpuReferenceDraws) {
    gl::HeadlessGl context;
    std::printf("OpenGL: %s\n", context.renderer().c_str());
    gl::GlReprojector gpu;
    ThreadPool pool(2);
    Reprojector cpu(pool);
    const Rgba8 background{20, 30, 40, 255};
    for (const bool reversed : {true, false}) {
        const ViewSpec source = camera(160, {0, 0, 0}, reversed);
        const DecodedView v = scene(source);
        const float far = codec::far_depth(source.depth_convention);
        const std::pair<const char*, ViewSpec> targets[] = {
            {"the same pose", source},
            {"1 cm nearer", posed(source, {0, 0, -0.01}, {0, 0, -1.01}, {0, 1, 0})},
            // Rows of pixel centres then fall on the triangles' horizontal edges: GL's fill rule draws a centre on
            // an edge in one triangle (none at a mesh's lower rim), the CPU's in both.
            {"5 cm sideways", posed(source, {0.05, 0, 0}, {0.05, 0, -1}, {0, 1, 0})},
            {"moved and pitched", posed(source, {0.05, 0.35, -0.4}, {0.05, 0.35 - 0.45, -1.4}, {0, 1, 0})},
            {"rolled 90 degrees", posed(source, {0, 0, -0.02}, {0, 0, -1.02}, {1, 0, 0})},
            {"turned 5 degrees", posed(source, {0, 0, 0}, {std::sin(5 * M_PI / 180), 0, -std::cos(5 * M_PI / 180)}, {0, 1, 0})},
        };
        for (const Splat splat : {Splat::point, Splat::adaptive, Splat::mesh, Splat::mesh_holes})
            for (const auto& [name, target_spec] : targets) {
                Image<Rgba8> ref_color(160, 160);
                Image<float> ref_depth(160, 160);
                ReprojectionTarget ref{ref_color.view(), ref_depth.view(), target_spec};
                ReprojectionStats stats;
                ASSERT_TRUE(cpu.reproject(v, ref, splat, &stats, background));
                ASSERT_GT(stats.drawn, 8000u) << name;
                ASSERT_TRUE(gpu.begin(target_spec, background));
                ASSERT_TRUE(gpu.draw(v, splat));
                Image<Rgba8> color(160, 160);
                Image<float> depth(160, 160);
                gpu.read(color.view(), depth.view());
                // Points: their colours are the source's, their depths each point's own. Meshes interpolate both,
                // the GPU in float, the CPU in double, and break ties on shared edges by other rules.
                const bool mesh = splat == Splat::mesh || splat == Splat::mesh_holes;
                const Difference d = compare(color, depth, ref_color, ref_depth, far, mesh ? 2 : 0, mesh ? 1e-5f : 1e-6f);
                EXPECT_GT(d.surface, 8000u) << name;
                EXPECT_LE(double(d.differ), mesh ? 0.01 * double(d.pixels) : 3.0)
                    << d.differ << " of " << d.pixels << " pixels differ: " << name << ", splat " << int(splat) << ", reversed " << reversed;
            }
    }
}

TEST(GlReprojection, RefusesWhatTheCpuReferenceRefuses) {
    gl::HeadlessGl context;
    gl::GlReprojector gpu;
    const ViewSpec spec = camera(32, {0, 0, 0}, true);
    const DecodedView v = scene(spec);
    ViewSpec singular = spec;
    singular.view = math::Mat4{};
    ASSERT_TRUE(gpu.begin(singular, Rgba8{1, 2, 3, 255}));
    EXPECT_FALSE(gpu.draw(v, Splat::point));
    ViewSpec empty = spec;
    empty.width = 0;
    EXPECT_FALSE(gpu.begin(empty, Rgba8{1, 2, 3, 255}));
    // Nothing drawn: the target is its background and the far depth.
    ASSERT_TRUE(gpu.begin(spec, Rgba8{1, 2, 3, 255}));
    Image<Rgba8> color(32, 32);
    Image<float> depth(32, 32);
    gpu.read(color.view(), depth.view());
    Image<Rgba8> wrong(16, 32);
    EXPECT_THROW(gpu.read(wrong.view(), depth.view()), std::invalid_argument);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            ASSERT_EQ(color.at(x, y), (Rgba8{1, 2, 3, 255}));
            ASSERT_EQ(depth.at(x, y), 0.0f);
        }
}

namespace {

// An eye's target, drawn by either backend.
struct EyeImages {
    Image<Rgba8> color;
    Image<float> depth;
    explicit EyeImages(int n) : color(n, n), depth(n, n) {}
    ReprojectionTarget target(const ViewSpec& spec) { return {color.view(), depth.view(), spec}; }
};

ViewSpec turned(ViewSpec spec, double degrees, const math::Vec3& eye = {0, 0, 0}) {
    const double a = degrees * M_PI / 180;
    return posed(spec, eye, {eye[0] + std::sin(a), eye[1], eye[2] - std::cos(a)}, {0, 1, 0});
}

// Two views, as a cube's faces or two screens' views are: of other sizes, turned 60° from each other.
std::shared_ptr<DecodedFrame> two_views(int shade) {
    auto frame = std::make_shared<DecodedFrame>();
    frame->views.push_back(scene(camera(160, {0, 0, 0}, true)));
    frame->views.push_back(scene(turned(camera(96, {0, 0, 0}, true), 60)));
    for (DecodedView& v : frame->views)
        for (int y = 0; y < v.color.height(); ++y)
            for (int x = 0; x < v.color.width(); ++x) v.color.at(x, y).b = std::uint8_t(v.color.at(x, y).b + shade);
    return frame;
}

}  // namespace

std::size_t surface_of(const Image<float>& depth, float far) {
    std::size_t n = 0;
    for (int y = 0; y < depth.height(); ++y)
        for (int x = 0; x < depth.width(); ++x) n += depth.at(x, y) != far;
    return n;
}

// A 160² eye drawn by both backends from the frame's views (the CPU's may be fewer: those that draw): the same
// pixels but for 3, and a surface on over 6000; the GPU's surface pixels.
std::size_t expect_eye_as_on_the_cpu(gl::GlEyeReprojection& gpu, CpuEyeReprojection& cpu, const std::shared_ptr<DecodedFrame>& frame,
                                     std::span<const DecodedView* const> views, std::span<const DecodedView* const> cpu_views,
                                     const ViewSpec& spec, const std::string& what) {
    const Rgba8 background{20, 30, 40, 255};
    const float far = codec::far_depth(DepthConvention::reversed);
    EyeImages on_gpu(160), on_cpu(160);
    auto gt = on_gpu.target(spec), ct = on_cpu.target(spec);
    gpu.draw({frame, views, Splat::adaptive, background, nullptr}, gt);
    cpu.draw({frame, cpu_views, Splat::adaptive, background, nullptr}, ct);
    const Difference d = compare(on_gpu.color, on_gpu.depth, on_cpu.color, on_cpu.depth, far, 0, 1e-6f);
    EXPECT_GT(d.surface, 6000u) << what;
    EXPECT_LE(d.differ, 3u) << what;
    return surface_of(on_gpu.depth, far);
}

TEST(GlEyeReprojection, EachViewIsUploadedOnceForAllEyesThatDrawItAndEveryEyeIsWhatTheCpuDraws) {
    ThreadPool pool(2);
    gl::GlEyeReprojection gpu(pool);
    CpuEyeReprojection cpu(pool);
    const Rgba8 background{20, 30, 40, 255};
    const float far = codec::far_depth(DepthConvention::reversed);
    // Eye a turned 30°, between the two views: it sees both. Eye b 1 cm beside the second view: that view alone.
    const ViewSpec a = turned(camera(160, {0, 0, 0}, true), 30), b = turned(camera(160, {0, 0, 0}, true), 60, {0.01, 0, 0});
    auto check_eye = [&](const std::shared_ptr<DecodedFrame>& f, std::vector<const DecodedView*> views, const ViewSpec& spec,
                         std::vector<const DecodedView*> cpu_views, const std::string& what) {
        return expect_eye_as_on_the_cpu(gpu, cpu, f, views, cpu_views, spec, what);
    };
    auto frame = two_views(0);
    // A third view no eye here draws (another screen's, in the `screens` layout): never uploaded.
    frame->views.push_back(scene(turned(camera(200, {0, 0, 0}, true), -90)));
    const std::vector<const DecodedView*> both{&frame->views[0], &frame->views[1]}, second{&frame->views[1]};
    const std::size_t seen_a = check_eye(frame, both, a, both, "eye a, both views");
    check_eye(frame, second, b, second, "eye b, the second view");
    check_eye(frame, both, a, both, "eye a again");
    EXPECT_EQ(gpu.views_uploaded(), 2u);
    // Eye a on the GPU shows more than the first view alone gives it: both layers were drawn.
    EyeImages first_only(160);
    auto ft = first_only.target(a);
    const DecodedView* first[] = {&frame->views[0]};
    cpu.draw({frame, first, Splat::adaptive, background, nullptr}, ft);
    EXPECT_GT(seen_a, surface_of(first_only.depth, far) + 2000);

    // The next frame, its views larger: uploaded at the eyes that draw them, its colours, not the last frame's. Eye b
    // first: its one layer, then eye a's second needs arrays of two larger layers, made again, and b's layer with them.
    auto next = two_views(40);
    next->views[0] = scene(camera(200, {0, 0, 0}, true));
    next->views[1] = scene(turned(camera(128, {0, 0, 0}, true), 60));
    const std::vector<const DecodedView*> next_both{&next->views[0], &next->views[1]}, next_second{&next->views[1]};
    check_eye(next, next_second, b, next_second, "eye b, the next frame");
    check_eye(next, next_both, a, next_both, "eye a, the next frame");
    check_eye(next, next_second, b, next_second, "eye b, the next frame again");
    EXPECT_EQ(gpu.views_uploaded(), 2u + 3u);

    // A view whose colour and depth differ in size, between two that are whole: it draws nothing, they draw.
    auto broken = two_views(80);
    DecodedView odd = scene(camera(96, {0, 0, 0}, true));
    odd.color = Image<Rgba8>(10, 10);
    broken->views.insert(broken->views.begin() + 1, std::move(odd));
    check_eye(broken, {&broken->views[0], &broken->views[1], &broken->views[2]}, a, {&broken->views[0], &broken->views[2]},
              "a view that draws nothing between two");

    // A view that is not of the frame, or no frame, is refused before anything is drawn; so is a target whose
    // colour and depth differ in size.
    EyeImages wrong(160);
    auto wt = wrong.target(a);
    EXPECT_THROW(gpu.draw({frame, next_both, Splat::adaptive, background, nullptr}, wt), std::invalid_argument);
    EXPECT_THROW(gpu.draw({nullptr, next_both, Splat::adaptive, background, nullptr}, wt), std::invalid_argument);
    Image<float> small_depth(80, 80);
    ReprojectionTarget mismatched{wrong.color.view(), small_depth.view(), a};
    EXPECT_THROW(gpu.draw({frame, both, Splat::adaptive, background, nullptr}, mismatched), std::invalid_argument);
}

TEST(GlEyeReprojection, AFrameIsUploadedAheadAsItCompletesAndDrawnAsIfTheEyeHadUploadedIt) {
    ThreadPool pool(2);
    gl::GlEyeReprojection gpu(pool);
    CpuEyeReprojection cpu(pool);
    const ViewSpec a = turned(camera(160, {0, 0, 0}, true), 30), c = turned(camera(160, {0, 0, 0}, true), -40);
    auto check_eye = [&](const std::shared_ptr<DecodedFrame>& f, std::vector<const DecodedView*> views, const ViewSpec& spec,
                         const std::string& what) { expect_eye_as_on_the_cpu(gpu, cpu, f, views, views, spec, what); };
    auto both = [](const std::shared_ptr<DecodedFrame>& f) { return std::vector<const DecodedView*>{&f->views[0], &f->views[1]}; };
    // Before any frame is drawn, nothing is known of what this node draws: nothing is uploaded ahead.
    auto first = two_views(0);
    first->number = 1;
    gpu.prepare(first);
    ASSERT_TRUE(gpu.uploads_done_within(std::chrono::seconds(30)));
    EXPECT_EQ(gpu.uploads_ahead().uploaded, 0u);
    check_eye(first, both(first), a, "the first frame, uploaded at the eye");
    EXPECT_EQ(gpu.views_uploaded(), 2u);

    // The next frame, its views larger (so other pixels), completes: its two views go up on the upload
    // thread, and the eye draws them (not the last frame's) without uploading anything itself.
    auto second = two_views(40);
    second->views[0] = scene(camera(200, {0, 0, 0}, true));
    second->views[1] = scene(turned(camera(128, {0, 0, 0}, true), 60));
    second->number = 2;
    gpu.prepare(second);
    ASSERT_TRUE(gpu.uploads_done_within(std::chrono::seconds(30)));
    EXPECT_EQ(gpu.uploads_ahead().uploaded, 1u);
    check_eye(second, both(second), a, "the second frame, uploaded ahead");
    check_eye(second, both(second), a, "the second frame again");
    EXPECT_EQ(gpu.views_uploaded(), 2u);
    EXPECT_EQ(gpu.uploads_ahead().taken, 1u);

    // A view no eye drew before (a face the head turned to), of a frame uploaded ahead: the eye uploads it into
    // the same arrays (made again, larger: the others uploaded again with it), and every view still draws.
    auto third = two_views(80);
    third->views.push_back(scene(turned(camera(240, {0, 0, 0}, true), -50)));
    third->number = 3;
    gpu.prepare(third);
    ASSERT_TRUE(gpu.uploads_done_within(std::chrono::seconds(30)));
    EXPECT_EQ(gpu.uploads_ahead().uploaded, 2u);
    check_eye(third, {&third->views[2]}, c, "a view not uploaded ahead, of a frame that was");
    check_eye(third, both(third), a, "the views uploaded ahead, after the arrays grew");
    EXPECT_EQ(gpu.views_uploaded(), 2u + 3u);
    EXPECT_EQ(gpu.uploads_ahead().taken, 2u);

    // The nodes agree on a frame after the one uploaded ahead (this node had it, the others did not): the eye
    // uploads that one, and the one uploaded ahead is never drawn.
    auto fourth = two_views(120), fifth = two_views(160);
    fourth->number = 4;
    fifth->number = 5;
    gpu.prepare(fourth);
    ASSERT_TRUE(gpu.uploads_done_within(std::chrono::seconds(30)));
    EXPECT_EQ(gpu.uploads_ahead().uploaded, 3u);
    check_eye(fifth, both(fifth), a, "a frame after the one uploaded ahead");
    EXPECT_EQ(gpu.views_uploaded(), 2u + 3u + 2u);
    // Uploading ahead goes on from a frame the eye uploaded itself.
    auto sixth = two_views(200);
    sixth->number = 6;
    gpu.prepare(sixth);
    ASSERT_TRUE(gpu.uploads_done_within(std::chrono::seconds(30)));
    check_eye(sixth, both(sixth), a, "the frame after that, uploaded ahead");
    EXPECT_EQ(gpu.views_uploaded(), 2u + 3u + 2u);
    EXPECT_EQ(gpu.uploads_ahead().uploaded, 4u);
    EXPECT_EQ(gpu.uploads_ahead().taken, 3u);
    EXPECT_EQ(gpu.uploads_ahead().failed, 0u);
    EXPECT_EQ(gpu.summary().find("no uploads ahead"), std::string::npos) << gpu.summary();
}

TEST(GlEyeReprojection, StopsWithAnUploadWaitingOrUnderWayAndEveryFrameGivenIsUploadedOrReplaced) {
    ThreadPool pool(2);
    auto frame = two_views(0);
    for (int round = 0; round < 3; ++round) {
        gl::GlEyeReprojection gpu(pool);
        EyeImages image(160);
        auto target = image.target(camera(160, {0, 0, 0}, true));
        const DecodedView* views[] = {&frame->views[0], &frame->views[1]};
        gpu.draw({frame, views, Splat::adaptive, Rgba8{0, 0, 0, 255}, nullptr}, target);
        for (int k = 0; k < 3; ++k) {
            auto next = two_views(k);
            next->number = std::uint64_t(k + 1);
            gpu.prepare(next);
        }
        if (round == 2) {  // the others stop with one waiting, or under way
            ASSERT_TRUE(gpu.uploads_done_within(std::chrono::seconds(30)));
            const auto counted = gpu.uploads_ahead();
            EXPECT_EQ(counted.uploaded + counted.replaced, 3u);
            EXPECT_GE(counted.uploaded, 1u);
        }
    }
}

TEST(GlEyeReprojection, ATargetBeyondTheGpusLimitsIsTheBackgroundAndTheLocalLayerAsOnTheCpu) {
    ThreadPool pool(2);
    gl::GlEyeReprojection gpu(pool);
    CpuEyeReprojection cpu(pool);
    auto frame = two_views(0);
    const DecodedView* views[] = {&frame->views[0]};
    // 16 385 × 2: wider than any view may be (protocol::max_view_extent), which neither backend draws views into.
    ViewSpec wide = camera(160, {0, 0, 0}, true);
    wide.width = std::uint16_t(max_view_extent + 1);
    wide.height = 2;
    wide.projection = math::with_depth_mapping(math::perspective(60, double(wide.width) / 2.0, 0.1, 100), true, true);
    LocalLayer::Part square{{{-5000, -5, -2.2}, {5000, -5, -2.2}, {5000, 5, -2.2}, {-5000, 5, -2.2}}, {{0, 1, 2}, {0, 2, 3}}, Rgba8{200, 60, 220, 255}};
    LocalLayer local({square}, false);
    Image<Rgba8> gc(wide.width, 2), cc(wide.width, 2);
    Image<float> gd(wide.width, 2), cd(wide.width, 2);
    ReprojectionTarget gt{gc.view(), gd.view(), wide}, ct{cc.view(), cd.view(), wide};
    gpu.draw({frame, views, Splat::adaptive, Rgba8{1, 2, 3, 255}, &local}, gt);
    cpu.draw({frame, views, Splat::adaptive, Rgba8{1, 2, 3, 255}, &local}, ct);
    std::size_t local_pixels = 0;
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < wide.width; ++x) {
            ASSERT_EQ(gc.at(x, y), cc.at(x, y)) << x << ", " << y;
            ASSERT_EQ(gd.at(x, y), cd.at(x, y)) << x << ", " << y;
            local_pixels += gc.at(x, y).r > 2 * gc.at(x, y).g && gc.at(x, y).b > 2 * gc.at(x, y).g;  // the square's hue, lit
        }
    EXPECT_GT(local_pixels, 1000u);
    EXPECT_EQ(gpu.views_uploaded(), 0u);
}

TEST(GlEyeReprojection, TheLocalLayerIsDepthCompositedWithTheViewsAsOnTheCpu) {
    ThreadPool pool(2);
    gl::GlEyeReprojection gpu(pool);
    CpuEyeReprojection cpu(pool);
    const Rgba8 background{20, 30, 40, 255}, local_color{200, 60, 220, 255};
    for (const bool reversed : {true, false}) {
        auto frame = std::make_shared<DecodedFrame>();
        frame->views.push_back(scene(camera(160, {0, 0, 0}, reversed)));
        const DecodedView* views[] = {&frame->views[0]};
        const float far = codec::far_depth(frame->views[0].view.spec.depth_convention);
        // A square 2.2 m ahead, through the remote's slanted surface (2 to 2.5 m): each is nearer in places.
        LocalLayer::Part square{{{-0.5, -0.5, -2.2}, {0.5, -0.5, -2.2}, {0.5, 0.5, -2.2}, {-0.5, 0.5, -2.2}}, {{0, 1, 2}, {0, 2, 3}}, local_color};
        LocalLayer local({square});
        const ViewSpec spec = posed(frame->views[0].view.spec, {0.02, 0, 0}, {0.02, 0, -1}, {0, 1, 0});
        EyeImages on_gpu(160), on_cpu(160);
        auto gt = on_gpu.target(spec), ct = on_cpu.target(spec);
        gpu.draw({frame, views, Splat::mesh, background, &local}, gt);
        cpu.draw({frame, views, Splat::mesh, background, &local}, ct);
        const Difference d = compare(on_gpu.color, on_gpu.depth, on_cpu.color, on_cpu.depth, far, 2, 1e-5f);
        EXPECT_LE(double(d.differ), 0.01 * double(d.pixels)) << d.differ << " of " << d.pixels << " differ, reversed " << reversed;
        // Both won somewhere: the square's lit colour (its hue) and the remote's surface.
        std::size_t local_pixels = 0, remote_pixels = 0;
        for (int y = 0; y < 160; ++y)
            for (int x = 0; x < 160; ++x) {
                const Rgba8 c = on_gpu.color.at(x, y);
                const bool square_hue = c.r > 2 * c.g && c.b > 2 * c.g && c.r > 80;
                local_pixels += square_hue;
                remote_pixels += !square_hue && on_gpu.depth.at(x, y) != far;
            }
        EXPECT_GT(local_pixels, 2000u) << "reversed " << reversed;
        EXPECT_GT(remote_pixels, 2000u) << "reversed " << reversed;
    }
}

TEST(GlEyeReprojection, TheTicksCutHidesTheRemovedSideAsOnTheCpuAndTheLocalLayerStays) {
    ThreadPool pool(2);
    gl::GlEyeReprojection gpu(pool);
    CpuEyeReprojection cpu(pool);
    const Rgba8 background{20, 30, 40, 255}, local_color{200, 60, 220, 255};
    auto frame = std::make_shared<DecodedFrame>();
    frame->views.push_back(scene(camera(160, {0, 0, 0}, true)));
    const DecodedView* views[] = {&frame->views[0]};
    const float far = codec::far_depth(frame->views[0].view.spec.depth_convention);
    // The local square on the right, where the plane x <= 0 removes the remote's surface: it stays.
    LocalLayer::Part square{{{0.2, -0.2, -1.5}, {0.6, -0.2, -1.5}, {0.6, 0.2, -1.5}, {0.2, 0.2, -1.5}}, {{0, 1, 2}, {0, 2, 3}}, local_color};
    LocalLayer local({square});
    const ViewSpec spec = frame->views[0].view.spec;
    EyeImages on_gpu(160), on_cpu(160);
    auto gt = on_gpu.target(spec), ct = on_cpu.target(spec);
    const std::array<double, 4> keep_left{1, 0, 0, 0};
    gpu.draw({frame, views, Splat::mesh, background, &local, keep_left}, gt);
    cpu.draw({frame, views, Splat::mesh, background, &local, keep_left}, ct);
    const Difference d = compare(on_gpu.color, on_gpu.depth, on_cpu.color, on_cpu.depth, far, 2, 1e-5f);
    EXPECT_LE(double(d.differ), 0.01 * double(d.pixels)) << d.differ << " of " << d.pixels << " differ";
    std::size_t remote_right = 0, remote_left = 0, local_pixels = 0;
    for (int y = 0; y < 160; ++y)
        for (int x = 0; x < 160; ++x) {
            const Rgba8 c = on_gpu.color.at(x, y);
            const bool square_hue = c.r > 2 * c.g && c.b > 2 * c.g && c.r > 80;
            local_pixels += square_hue;
            const bool remote = !square_hue && on_gpu.depth.at(x, y) != far;
            (x < 78 ? remote_left : remote_right) += remote && (x < 78 || x > 82);
        }
    EXPECT_EQ(remote_right, 0u) << "the remote's surface beyond the plane is hidden";
    EXPECT_GT(remote_left, 3000u);
    EXPECT_GT(local_pixels, 500u) << "the local square beyond the plane is not the remote's: it stays";
}

TEST(GlEyeReprojection, AsIsIsTheViewScaledAsTheCpuScalesIt) {
    ThreadPool pool(2);
    gl::GlEyeReprojection gpu(pool);
    CpuEyeReprojection cpu(pool);
    const Rgba8 background{20, 30, 40, 255};
    std::shared_ptr<DecodedFrame> frame;
    for (const bool reversed : {true, false}) {
        frame = two_views(0);  // a margin of background around each: display.background shows there
        frame->views[1] = scene(camera(96, {0, 0, 0}, reversed));
        const DecodedView* own[] = {&frame->views[1]};
        // The screen's size, larger (a view at views.scale below 1), smaller, and of another shape.
        for (const auto& [w, h] : {std::pair{96, 96}, std::pair{250, 170}, std::pair{40, 33}, std::pair{301, 64}}) {
            Image<Rgba8> on_gpu(w, h), on_cpu(w, h);
            gpu.draw_asis({frame, own, Splat::adaptive, background, nullptr}, on_gpu.view());
            cpu.draw_asis({frame, own, Splat::adaptive, background, nullptr}, on_cpu.view());
            std::size_t shown = 0, back = 0;
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    ASSERT_EQ(on_gpu.at(x, y), on_cpu.at(x, y)) << w << "x" << h << " at " << x << ", " << y << ", reversed " << reversed;
                    (on_cpu.at(x, y) == background ? back : shown) += 1;
                }
            EXPECT_GT(shown, std::size_t(w * h) / 2);
            EXPECT_GT(back, 0u);
        }
    }
    // No view: the background.
    Image<Rgba8> none(50, 40);
    gpu.draw_asis({frame, {}, Splat::adaptive, background, nullptr}, none.view());
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 50; ++x) ASSERT_EQ(none.at(x, y), background);
    EXPECT_EQ(gpu.views_uploaded(), 2u) << "a frame's view uploaded once for every size";
}

TEST(GlEyeReprojection, TheHolesTheNewestFrameLeavesAreFilledFromTheFrameBeforeAsOnTheCpu) {
    ThreadPool pool(2);
    gl::GlEyeReprojection gpu(pool);
    CpuEyeReprojection cpu(pool);
    // The eye 0.3 m to the right of the newest frame's: 20 columns past its right edge, which the frame before
    // (from 0.6 m) covers.
    auto frame = std::make_shared<DecodedFrame>();
    frame->views.push_back(scene(camera(160, {0, 0, 0}, true)));
    const DecodedView older = scene(camera(160, {0.6, 0, 0}, true));
    const DecodedView* views[] = {&frame->views[0]};
    const DecodedView* olders[] = {&older};
    const ViewSpec spec = camera(160, {0.3, 0, 0}, true);
    const Rgba8 background{20, 30, 40, 255};
    const float far = codec::far_depth(DepthConvention::reversed);
    {
        EyeImages on_gpu(160), on_cpu(160), unfilled(160);
        auto gt = on_gpu.target(spec), ct = on_cpu.target(spec), ut = unfilled.target(spec);
        gpu.draw({frame, views, Splat::adaptive, background, nullptr, {}, std::nullopt, olders}, gt);
        cpu.draw({frame, views, Splat::adaptive, background, nullptr, {}, std::nullopt, olders}, ct);
        EXPECT_GT(gpu.last_fill().filled, 1000u);
        EXPECT_EQ(gpu.last_fill().filled, cpu.last_fill().filled);
        const Difference d = compare(on_gpu.color, on_gpu.depth, on_cpu.color, on_cpu.depth, far, 0, 1e-6f);
        EXPECT_LE(d.differ, 3u);
        gpu.draw({frame, views, Splat::adaptive, background, nullptr}, ut);
        EXPECT_EQ(gpu.last_fill().filled, 0u);
        EXPECT_GT(surface_of(on_gpu.depth, far), surface_of(unfilled.depth, far) + 1000);
    }
    {
        // A local square 1.5 m ahead over the rim: on the GPU it is drawn before the fill, so the rim pixels it
        // covers are no holes and show it; the CPU fills first and draws it after, the nearer winning. The two
        // differ there only, where the CPU filled what the GPU did not.
        LocalLayer::Part square{{{0.75, -0.2, -1.5}, {1.2, -0.2, -1.5}, {1.2, 0.2, -1.5}, {0.75, 0.2, -1.5}}, {{0, 1, 2}, {0, 2, 3}},
                                Rgba8{200, 60, 220, 255}};
        LocalLayer local({square}, false);
        EyeImages on_gpu(160), on_cpu(160);
        auto gt = on_gpu.target(spec), ct = on_cpu.target(spec);
        gpu.draw({frame, views, Splat::adaptive, background, &local, {}, std::nullopt, olders}, gt);
        cpu.draw({frame, views, Splat::adaptive, background, &local, {}, std::nullopt, olders}, ct);
        const std::size_t gpu_filled = gpu.last_fill().filled, cpu_filled = cpu.last_fill().filled;
        EXPECT_GT(cpu_filled, gpu_filled + 100) << "the square covers part of the rim";
        const Difference d = compare(on_gpu.color, on_gpu.depth, on_cpu.color, on_cpu.depth, far, 2, 1e-5f);
        EXPECT_LE(d.differ, cpu_filled - gpu_filled + 3);
    }
}
