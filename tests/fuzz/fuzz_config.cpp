// libFuzzer target: arbitrary text through the config loader (CONFIG.md §3), the seeds being the
// example configs of config/. Whatever it accepts must come back out of to_json() as a document it
// accepts again and writes alike: loader and writer agree, so the effective settings the gateway
// shows (GET /settings) always load as the file they came from.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "common/config/config_loader.hpp"

using namespace hrr::config;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const LoadResult loaded = parse_config(text, "/nonexistent-fuzz-dir");
    if (loaded.config.has_value() != loaded.errors.empty()) std::abort();  // a config exactly when no error
    for (const auto& e : loaded.errors)
        if (e.reason.empty()) std::abort();  // every refusal says why
    if (!loaded.config) return 0;
    const nlohmann::json written = to_json(*loaded.config);
    const LoadResult again = parse_config(written, "/nonexistent-fuzz-dir");
    if (!again.config || to_json(*again.config) != written) std::abort();
    return 0;
}
