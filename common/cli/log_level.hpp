#pragma once
// --log-level for every program: a name spdlog knows, or a clear error (spdlog's own from_str
// turns a typo into "off" and the program goes silent).

#include <spdlog/spdlog.h>

#include <stdexcept>
#include <string>

namespace hrr {

inline spdlog::level::level_enum log_level(const std::string& name) {
    for (const char* known : {"trace", "debug", "info", "warn", "warning", "error", "critical", "off"})
        if (name == known) return spdlog::level::from_str(name == "warning" ? "warn" : name);
    throw std::invalid_argument("--log-level " + name + " is not one of trace, debug, info, warn, error, critical, off");
}

}  // namespace hrr
