#pragma once
// The tests' CAVE: a 3 m cube with front (node 1), left (2), right in stereo
// (3) and floor (4) screens of 1600² pixels, a viewer's head at 1.7 m.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/config/config_loader.hpp"

namespace hrr::test {

inline nlohmann::json cave_json() {
    return nlohmann::json::parse(R"({
      "version": 1,
      "remote": {"role": "connect", "address": "127.0.0.1:4000"},
      "nodes": [{"rank": 1}, {"rank": 2}, {"rank": 3}, {"rank": 4}],
      "screens": [
        {"name": "front", "node": 1, "size": [1600, 1600], "bottom_left": [-1.5, 0, -1.5], "bottom_right": [1.5, 0, -1.5], "top_left": [-1.5, 3, -1.5]},
        {"name": "left", "node": 2, "size": [1600, 1600], "bottom_left": [-1.5, 0, 1.5], "bottom_right": [-1.5, 0, -1.5], "top_left": [-1.5, 3, 1.5]},
        {"name": "right", "node": 3, "size": [1600, 1600], "bottom_left": [1.5, 0, -1.5], "bottom_right": [1.5, 0, 1.5], "top_left": [1.5, 3, -1.5], "eye": "stereo"},
        {"name": "floor", "node": 4, "size": [1600, 1600], "bottom_left": [-1.5, 0, 1.5], "bottom_right": [1.5, 0, 1.5], "top_left": [-1.5, 0, -1.5]}
      ]
    })");
}

// The config of a document that must be valid (the test fails otherwise).
inline config::ClusterConfig valid_config(const nlohmann::json& document) {
    auto result = config::parse_config(document, std::filesystem::temp_directory_path());
    EXPECT_TRUE(result.config) << (result.errors.empty() ? "" : result.errors[0].line());
    return result.config ? *result.config : config::ClusterConfig{};
}

}  // namespace hrr::test
