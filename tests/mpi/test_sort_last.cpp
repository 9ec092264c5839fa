// Sort-last over real MPI ranks (mpirun -np 3): the composited image of the
// scene split over ranks equals, pixel for pixel, the image one process
// renders of the whole scene, in both depth conventions, with variants hidden
// across ranks and a part turning.
#include <gtest/gtest.h>
#include <mpi.h>

#include <stdexcept>

#include "common/math/camera.hpp"
#include "remote/scene/procedural_scene.hpp"
#include "remote/server/sort_last.hpp"

using namespace hrr;
using namespace hrr::remote;

namespace {

int rank = 0, ranks = 1;

SceneSource test_scene() {
    SceneSource s;
    s.meshes = turbine_scene();
    s.meshes.push_back(TriangleMesh{"floor", {{-3, -3, -1}, {3, -3, -1}, {3, 3, -1}, {-3, 3, -1}}, {{0, 1, 2}, {0, 2, 3}}});
    s.parts = {TurningPart{{2}, {0, 0, 0}, {0, 0, 1}, 10}};
    s.timestep_count = 36;
    return s;
}

protocol::ViewSpec view(protocol::DepthConvention c) {
    protocol::ViewSpec v;
    v.width = 160;
    v.height = 120;
    v.view = math::look_at({2.5, -3.5, 2.0}, {0, 0, 0}, {0, 0, 1});
    v.projection = math::perspective(50, 160.0 / 120, 0.05, 50);
    if (c == protocol::DepthConvention::reversed) {
        v.depth_convention = c;
        v.depth_range = protocol::DepthRange::zero_to_one;
        v.projection = math::reversed_depth(v.projection);
    }
    return v;
}

}  // namespace

TEST(CompositeNearer, KeepsTheNearerPixelByConvention) {
    Image<Rgba8> color(2, 1, Rgba8{1, 1, 1, 255}), other_color(2, 1, Rgba8{2, 2, 2, 255});
    Image<float> depth(2, 1), other_depth(2, 1);
    depth.at(0, 0) = 0.5f, other_depth.at(0, 0) = 0.4f;
    depth.at(1, 0) = 0.5f, other_depth.at(1, 0) = 0.5f;  // a tie keeps what is there
    composite_nearer(color.view(), depth.view(), other_color.view(), other_depth.view(), protocol::DepthConvention::standard);
    EXPECT_EQ(depth.at(0, 0), 0.4f);
    EXPECT_EQ(color.at(0, 0).r, 2);
    EXPECT_EQ(color.at(1, 0).r, 1);
    composite_nearer(color.view(), depth.view(), other_color.view(), other_depth.view(), protocol::DepthConvention::reversed);
    EXPECT_EQ(depth.at(0, 0), 0.4f) << "reversed: larger is nearer, 0.4 stays against 0.4";
}

TEST(SortLast, CompositeEqualsTheWholeSceneRenderedAlone) {
    ASSERT_GE(ranks, 2) << "run under mpirun with at least two ranks";
    const SceneSource scene = test_scene();
    const auto owner = assign_meshes(scene.meshes, ranks);
    ThreadPool pool(1);
    auto local = make_renderer(share_of(scene, owner, rank), pool);
    if (rank != 0) {
        run_sort_last_worker(MPI_COMM_WORLD, *local);
        return;
    }
    auto whole = make_renderer(scene, pool);
    {
        SortLastRenderer sort_last(MPI_COMM_WORLD, std::move(local), scene_info_of(scene));
        EXPECT_EQ(sort_last.scene_info().variants.size(), scene.meshes.size());
        for (auto c : {protocol::DepthConvention::standard, protocol::DepthConvention::reversed})
            for (int step : {0, 7}) {
                if (step == 7) {
                    ASSERT_TRUE(sort_last.set_variant_visible("hub", false));
                    whole->set_variant_visible("hub", false);
                }
                const auto v = view(c);
                Image<Rgba8> a(v.width, v.height), b(v.width, v.height);
                Image<float> da(v.width, v.height), db(v.width, v.height);
                sort_last.render(v, step, {}, {0.1f, 0.2f, 0.3f, 1}, a.view(), da.view());
                whole->render(v, step, {}, {0.1f, 0.2f, 0.3f, 1}, b.view(), db.view());
                std::size_t surface = 0;
                for (std::size_t i = 0; i < da.size(); ++i) {
                    ASSERT_EQ(da.data()[i], db.data()[i]) << "pixel " << i << " step " << step;
                    ASSERT_EQ(a.data()[i], b.data()[i]) << "pixel " << i << " step " << step;
                    surface += da.data()[i] != (c == protocol::DepthConvention::standard ? 1.0f : 0.0f);
                }
                EXPECT_GT(surface, da.size() / 4);
                sort_last.set_variant_visible("hub", true);
                whole->set_variant_visible("hub", true);
            }
        EXPECT_FALSE(sort_last.set_variant_visible("no such part", false));
    }  // tells the other ranks to stop
}

namespace {
// A rank whose renderer cannot render (memory, a driver, a bug): it throws.
class FailingRenderer final : public Renderer {
public:
    void render(const protocol::ViewSpec&, std::int32_t, const std::vector<protocol::Light>&, const std::array<float, 4>&, ImageView<Rgba8>,
                ImageView<float>) override {
        throw std::runtime_error("out of device memory");
    }
    bool set_variant_visible(const std::string&, bool) override { return true; }
    void set_parameter(std::uint16_t, const protocol::ParameterValue&) override {}
    SceneInfo scene_info() const override { return {}; }
};
}  // namespace

TEST(SortLast, ARankThatCannotRenderFailsTheRequestInsteadOfHangingRankZero) {
    const SceneSource scene = test_scene();
    const auto owner = assign_meshes(scene.meshes, ranks);
    ThreadPool pool(1);
    if (rank == ranks - 1) {  // the last rank fails every job
        FailingRenderer failing;
        run_sort_last_worker(MPI_COMM_WORLD, failing);
        return;
    }
    auto local = make_renderer(share_of(scene, owner, rank), pool);
    if (rank != 0) {
        run_sort_last_worker(MPI_COMM_WORLD, *local);
        return;
    }
    SortLastRenderer sort_last(MPI_COMM_WORLD, std::move(local), scene_info_of(scene));
    const auto v = view(protocol::DepthConvention::standard);
    Image<Rgba8> color(v.width, v.height);
    Image<float> depth(v.width, v.height);
    try {
        sort_last.render(v, 0, {}, {0, 0, 0, 1}, color.view(), depth.view());
        ADD_FAILURE() << "a failed rank's share was composited as if it had rendered";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("rank " + std::to_string(ranks - 1)), std::string::npos) << e.what();
    }
    // The ranks are still in step: the next job is answered too (and fails the same way).
    EXPECT_THROW(sort_last.render(v, 1, {}, {0, 0, 0, 1}, color.view(), depth.view()), std::runtime_error);
}

int main(int argc, char** argv) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    ::testing::InitGoogleTest(&argc, argv);
    if (rank != 0) ::testing::GTEST_FLAG(filter) = "SortLast.*";  // the workers only serve
    const int failed = RUN_ALL_TESTS();
    int any = 0;
    MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    MPI_Finalize();
    return any;
}
