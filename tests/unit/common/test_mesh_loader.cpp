#include <gtest/gtest.h>

#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/mesh/mesh_loader.hpp"

using namespace hrr;

namespace {

std::filesystem::path temp_file(const std::string& name, const std::string& bytes, bool gzip = false) {
    const auto path = std::filesystem::temp_directory_path() / ("hrr-mesh-" + std::to_string(::getpid()) + "-" + name);
    if (gzip) {
        gzFile f = gzopen(path.c_str(), "wb");
        gzwrite(f, bytes.data(), unsigned(bytes.size()));
        gzclose(f);
    } else {
        std::ofstream(path, std::ios::binary) << bytes;
    }
    return path;
}

std::string binary_stl(int triangles) {
    std::string s(80, ' ');
    s.replace(0, 5, "solid");  // binary files may start with "solid" too
    for (int i = 0; i < 4; ++i) s.push_back(char((triangles >> (8 * i)) & 0xff));
    for (int t = 0; t < triangles; ++t) {
        float values[12] = {0, 0, 1, 0, 0, float(t), 1, 0, float(t), 0, 1, float(t)};
        s.append(reinterpret_cast<const char*>(values), sizeof values);
        s.append(2, '\0');
    }
    return s;
}

}  // namespace

TEST(ObjLoader, GroupsPolygonsAndIndexForms) {
    const std::string obj =
        "# comment\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
        "g wheel\nf 1/1/1 2/1/1 3/1/1 4/1/1\n"  // a quad: two triangles
        "g frame\nf -4 -3 -2\n"                  // relative indices
        "g wheel\nf 1//1 3//1 4//1\n";           // back to the first group
    const auto meshes = parse_obj(obj, "bike");
    ASSERT_EQ(meshes.size(), 2u);
    EXPECT_EQ(meshes[0].name, "wheel");
    EXPECT_EQ(meshes[0].triangles.size(), 3u);
    EXPECT_EQ(meshes[0].vertices.size(), 4u);
    EXPECT_EQ(meshes[1].name, "frame");
    EXPECT_EQ(meshes[1].triangles.size(), 1u);
    EXPECT_EQ(meshes[1].vertices.size(), 3u) << "each mesh keeps only the vertices it uses";
    for (const auto& m : meshes)
        for (const auto& t : m.triangles)
            for (auto i : t) EXPECT_LT(i, m.vertices.size());
}

TEST(ObjLoader, ErrorsNameTheLine) {
    for (const std::string bad : {"v 0 0 0\nf 1 2 3\n", "v 0 0\n", "v 0 0 0\nv 1 0 0\nf 1 2\n", "v nan 0 0\n", "# nothing\n",
                                  "v 0 0 0\nf 1 x 1\n"}) {
        try {
            parse_obj(bad, "bad.obj");
            ADD_FAILURE() << "accepted: " << bad;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("bad.obj"), std::string::npos) << e.what();
        }
    }
}

TEST(StlLoader, AsciiSolidsAreVariants) {
    const std::string stl =
        "solid inlet\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\n"
        "endsolid inlet\nsolid outlet\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 1\n   vertex 1 0 1\n   vertex 0 1 1\n"
        "  endloop\n endfacet\nendsolid outlet\n";
    const auto meshes = parse_stl(stl, "x");
    ASSERT_EQ(meshes.size(), 2u);
    EXPECT_EQ(meshes[0].name, "inlet");
    EXPECT_EQ(meshes[1].name, "outlet");
    EXPECT_EQ(meshes[1].vertices[0][2], 1.0f);
}

TEST(StlLoader, BinaryEvenWhenTheHeaderSaysSolid) {
    const auto meshes = parse_stl(binary_stl(5), "part");
    ASSERT_EQ(meshes.size(), 1u);
    EXPECT_EQ(meshes[0].triangles.size(), 5u);
    EXPECT_EQ(meshes[0].vertices[3 * 4 + 2][2], 4.0f);
    auto cut = binary_stl(5);
    cut.resize(cut.size() - 10);
    EXPECT_THROW(parse_stl(cut, "cut"), std::runtime_error);
}

TEST(MeshFiles, GzipIsRecognisedByContent) {
    const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    const auto plain = temp_file("a.obj", obj);
    const auto packed = temp_file("b.obj.gz", obj, true);
    EXPECT_EQ(load_meshes(plain)[0].triangles.size(), 1u);
    EXPECT_EQ(load_meshes(packed)[0].triangles.size(), 1u);
    EXPECT_EQ(load_meshes(temp_file("c.stl.gz", binary_stl(7), true))[0].triangles.size(), 7u);
    EXPECT_THROW(load_meshes(temp_file("d.ply", obj)), std::runtime_error);
    EXPECT_THROW(load_meshes("/nonexistent/x.obj"), std::runtime_error);
    auto broken = temp_file("e.obj.gz", obj, true);
    std::filesystem::resize_file(broken, 12);
    EXPECT_THROW(load_meshes(broken), std::runtime_error);
}

TEST(MeshFiles, TheOpenFoamMotorbikeLoadsWhenInstalled) {
    const std::filesystem::path bike = "/usr/share/doc/openfoam-examples/examples/resources/geometry/motorBike.obj.gz";
    if (!std::filesystem::exists(bike)) GTEST_SKIP() << "openfoam-examples is not installed";
    const auto meshes = load_meshes(bike);
    std::size_t triangles = 0;
    for (const auto& m : meshes) triangles += m.triangles.size();
    EXPECT_GT(meshes.size(), 10u);
    EXPECT_GT(triangles, 300000u);
}
