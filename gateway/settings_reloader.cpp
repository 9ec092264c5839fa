#include "gateway/settings_reloader.hpp"

#include <spdlog/spdlog.h>

#include <csignal>

namespace hrr::gateway {

SettingsReloader::SettingsReloader(boost::asio::io_context& io, SettingsControl& settings) : signals_(io, SIGHUP), settings_(settings) { wait(); }

void SettingsReloader::stop() {
    boost::system::error_code ignored;
    signals_.cancel(ignored);
}

void SettingsReloader::wait() {
    signals_.async_wait(guard_.wrap([this](const boost::system::error_code& ec, int) {
        if (ec) return;
        const auto outcome = settings_.reload();
        if (outcome.applied) spdlog::info("SIGHUP: config reloaded; changed: {}", outcome.changed);
        else {
            for (const auto& line : outcome.errors) spdlog::error("SIGHUP: {}", line);
            spdlog::error("SIGHUP: the file is refused (the lines above); the running settings stay");
        }
        wait();
    }));
}

}  // namespace hrr::gateway
