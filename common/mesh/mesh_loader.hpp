#pragma once
// Triangle meshes from Wavefront OBJ and STL (ASCII and binary), each also
// gzip-compressed (by content, not by name). OBJ groups and objects, and each
// STL solid, become separate meshes: the variants a client can switch.
// A file that cannot be read or parsed throws std::runtime_error naming the
// file and line; nothing half-loaded is returned.

#include <filesystem>
#include <string>
#include <vector>

#include "common/mesh/triangle_mesh.hpp"

namespace hrr {

std::vector<TriangleMesh> load_meshes(const std::filesystem::path& path);

// The parsers, on bytes already in memory (what the tests and the fuzzer use).
std::vector<TriangleMesh> parse_obj(const std::string& text, const std::string& default_name);
std::vector<TriangleMesh> parse_stl(const std::string& bytes, const std::string& default_name);

// The whole file, gunzipped when it starts with the gzip magic.
std::string read_maybe_gzipped(const std::filesystem::path& path);

}  // namespace hrr
