#include "common/mesh/mesh_loader.hpp"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>

namespace hrr {

Bounds3 bounds_of(const std::vector<TriangleMesh>& meshes) {
    Bounds3 b;
    for (const auto& m : meshes)
        for (const auto& v : m.vertices) b.extend(v);
    return b;
}

std::string read_maybe_gzipped(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open " + path.string());
    std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (raw.size() < 2 || static_cast<unsigned char>(raw[0]) != 0x1f || static_cast<unsigned char>(raw[1]) != 0x8b) return raw;
    z_stream z{};
    if (inflateInit2(&z, 15 + 32) != Z_OK) throw std::runtime_error("zlib: cannot start inflating " + path.string());
    std::string out;
    out.resize(raw.size() * 4 + 1024);
    z.next_in = reinterpret_cast<Bytef*>(raw.data());
    z.avail_in = static_cast<uInt>(raw.size());
    int status = Z_OK;
    while (status != Z_STREAM_END) {
        if (z.total_out == out.size()) out.resize(out.size() * 2);
        z.next_out = reinterpret_cast<Bytef*>(out.data() + z.total_out);
        z.avail_out = static_cast<uInt>(out.size() - z.total_out);
        status = inflate(&z, Z_NO_FLUSH);
        if (status != Z_OK && status != Z_STREAM_END) {
            inflateEnd(&z);
            throw std::runtime_error(path.string() + " is not a valid gzip stream");
        }
    }
    out.resize(z.total_out);
    inflateEnd(&z);
    return out;
}

namespace {

struct Cursor {
    const char* p;
    const char* end;
    void skip_space() {
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    }
    std::string_view word() {
        skip_space();
        const char* start = p;
        while (p < end && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') ++p;
        return {start, std::size_t(p - start)};
    }
    bool number(float& out) {
        const auto w = word();
        if (w.empty()) return false;
        const auto r = std::from_chars(w.data(), w.data() + w.size(), out);
        return r.ec == std::errc() && r.ptr == w.data() + w.size();
    }
};

// Calls f(line_number, cursor) for each line of `text`.
template <class F>
void for_each_line(const std::string& text, F&& f) {
    const char* p = text.data();
    const char* end = p + text.size();
    std::size_t line = 0;
    while (p < end) {
        const char* eol = static_cast<const char*>(std::memchr(p, '\n', std::size_t(end - p)));
        if (!eol) eol = end;
        Cursor c{p, eol};
        f(++line, c);
        p = eol + 1;
    }
}

[[noreturn]] void fail(const std::string& name, std::size_t line, const std::string& what) {
    throw std::runtime_error(name + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

std::vector<TriangleMesh> parse_obj(const std::string& text, const std::string& name) {
    std::vector<std::array<float, 3>> positions;
    // Faces per group name, referring to global vertex indices; remapped per mesh at the end.
    std::vector<std::pair<std::string, std::vector<std::array<std::uint32_t, 3>>>> groups;
    groups.push_back({name, {}});
    std::vector<std::int64_t> face;
    for_each_line(text, [&](std::size_t line, Cursor& c) {
        const auto keyword = c.word();
        if (keyword == "v") {
            std::array<float, 3> v{};
            if (!c.number(v[0]) || !c.number(v[1]) || !c.number(v[2])) fail(name, line, "vertex needs three numbers");
            for (float x : v)
                if (!std::isfinite(x)) fail(name, line, "vertex is not finite");
            positions.push_back(v);
        } else if (keyword == "f") {
            face.clear();
            while (true) {
                auto w = c.word();
                if (w.empty()) break;
                w = w.substr(0, w.find('/'));  // v, v/vt, v//vn, v/vt/vn: only the position matters
                std::int64_t index = 0;
                const auto r = std::from_chars(w.data(), w.data() + w.size(), index);
                if (r.ec != std::errc() || index == 0) fail(name, line, "bad vertex index '" + std::string(w) + "'");
                if (index < 0) index += std::int64_t(positions.size()) + 1;  // relative to the end
                if (index < 1 || index > std::int64_t(positions.size())) fail(name, line, "vertex index out of range");
                face.push_back(index - 1);
            }
            if (face.size() < 3) fail(name, line, "face with fewer than three vertices");
            for (std::size_t i = 1; i + 1 < face.size(); ++i)  // a fan: polygons of OBJ files are convex
                groups.back().second.push_back({std::uint32_t(face[0]), std::uint32_t(face[i]), std::uint32_t(face[i + 1])});
        } else if (keyword == "g" || keyword == "o") {
            std::string group(c.word());
            if (group.empty()) group = name;
            groups.push_back({group, {}});
        }
    });
    // Merge groups of the same name, keep first-seen order, and give each mesh its own vertices.
    std::vector<TriangleMesh> meshes;
    std::map<std::string, std::size_t> by_name;
    std::vector<std::vector<std::uint32_t>> local_index;  // per mesh: global vertex → its own
    for (auto& [group, tris] : groups) {
        if (tris.empty()) continue;
        auto [it, fresh] = by_name.try_emplace(group, meshes.size());
        if (fresh) {
            meshes.push_back(TriangleMesh{group, {}, {}});
            local_index.emplace_back(positions.size(), UINT32_MAX);
        }
        TriangleMesh& mesh = meshes[it->second];
        auto& local = local_index[it->second];
        for (const auto& t : tris) {
            std::array<std::uint32_t, 3> out{};
            for (int k = 0; k < 3; ++k) {
                if (local[t[k]] == UINT32_MAX) {
                    local[t[k]] = std::uint32_t(mesh.vertices.size());
                    mesh.vertices.push_back(positions[t[k]]);
                }
                out[k] = local[t[k]];
            }
            mesh.triangles.push_back(out);
        }
    }
    if (meshes.empty()) throw std::runtime_error(name + ": no faces");
    return meshes;
}

namespace {

std::vector<TriangleMesh> parse_binary_stl(const std::string& bytes, const std::string& name) {
    if (bytes.size() < 84) throw std::runtime_error(name + ": binary STL shorter than its header");
    std::uint32_t count = 0;
    for (int i = 0; i < 4; ++i) count |= std::uint32_t(static_cast<unsigned char>(bytes[80 + i])) << (8 * i);
    if (bytes.size() < 84 + std::size_t(count) * 50) throw std::runtime_error(name + ": binary STL cut short");
    TriangleMesh mesh{name, {}, {}};
    mesh.vertices.reserve(std::size_t(count) * 3);
    mesh.triangles.reserve(count);
    for (std::uint32_t t = 0; t < count; ++t) {
        const char* rec = bytes.data() + 84 + std::size_t(t) * 50 + 12;  // skip the normal
        std::array<std::uint32_t, 3> tri{};
        for (int k = 0; k < 3; ++k) {
            std::array<float, 3> v{};
            for (int a = 0; a < 3; ++a) {
                std::uint32_t bits = 0;
                for (int i = 0; i < 4; ++i) bits |= std::uint32_t(static_cast<unsigned char>(rec[12 * k + 4 * a + i])) << (8 * i);
                std::memcpy(&v[a], &bits, 4);
                if (!std::isfinite(v[a])) throw std::runtime_error(name + ": triangle " + std::to_string(t) + " is not finite");
            }
            tri[k] = std::uint32_t(mesh.vertices.size());
            mesh.vertices.push_back(v);
        }
        mesh.triangles.push_back(tri);
    }
    return {std::move(mesh)};
}

std::vector<TriangleMesh> parse_ascii_stl(const std::string& text, const std::string& name) {
    std::vector<TriangleMesh> meshes;
    std::vector<std::array<float, 3>> loop;
    for_each_line(text, [&](std::size_t line, Cursor& c) {
        const auto keyword = c.word();
        if (keyword == "solid") {
            std::string solid(c.word());
            meshes.push_back(TriangleMesh{solid.empty() ? name : solid, {}, {}});
        } else if (keyword == "vertex") {
            std::array<float, 3> v{};
            if (!c.number(v[0]) || !c.number(v[1]) || !c.number(v[2])) fail(name, line, "vertex needs three numbers");
            for (float x : v)
                if (!std::isfinite(x)) fail(name, line, "vertex is not finite");
            loop.push_back(v);
        } else if (keyword == "endloop") {
            if (meshes.empty()) fail(name, line, "facet outside a solid");
            if (loop.size() != 3) fail(name, line, "facet with " + std::to_string(loop.size()) + " vertices");
            auto& mesh = meshes.back();
            const auto first = std::uint32_t(mesh.vertices.size());
            mesh.vertices.insert(mesh.vertices.end(), loop.begin(), loop.end());
            mesh.triangles.push_back({first, first + 1, first + 2});
            loop.clear();
        }
    });
    std::erase_if(meshes, [](const TriangleMesh& m) { return m.triangles.empty(); });
    if (meshes.empty()) throw std::runtime_error(name + ": no facets");
    return meshes;
}

}  // namespace

std::vector<TriangleMesh> parse_stl(const std::string& bytes, const std::string& name) {
    // "solid" starts ASCII files, but binary headers may say it too: a binary
    // file is one whose size matches its triangle count.
    if (bytes.size() >= 84) {
        std::uint32_t count = 0;
        for (int i = 0; i < 4; ++i) count |= std::uint32_t(static_cast<unsigned char>(bytes[80 + i])) << (8 * i);
        if (bytes.size() == 84 + std::size_t(count) * 50) return parse_binary_stl(bytes, name);
    }
    if (bytes.rfind("solid", 0) == 0) return parse_ascii_stl(bytes, name);
    return parse_binary_stl(bytes, name);
}

std::vector<TriangleMesh> load_meshes(const std::filesystem::path& path) {
    std::string name = path.filename().string();
    for (const char* suffix : {".gz", ".obj", ".stl", ".OBJ", ".STL"})
        if (name.size() > std::strlen(suffix) && name.ends_with(suffix)) name.resize(name.size() - std::strlen(suffix));
    const std::string bytes = read_maybe_gzipped(path);
    std::string lower = path.string();
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
    if (lower.ends_with(".obj") || lower.ends_with(".obj.gz")) return parse_obj(bytes, name);
    if (lower.ends_with(".stl") || lower.ends_with(".stl.gz")) return parse_stl(bytes, name);
    throw std::runtime_error(path.string() + ": not an .obj or .stl file (optionally .gz)");
}

}  // namespace hrr
