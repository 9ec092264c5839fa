#pragma once
// SIGHUP: the config file read again and its run-time settings applied (SettingsControl::reload); an
// invalid file changes nothing and says why, a line an error.

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>

#include "common/concurrency/callback_guard.hpp"
#include "gateway/settings_control.hpp"

namespace hrr::gateway {

class SettingsReloader {
public:
    SettingsReloader(boost::asio::io_context& io, SettingsControl& settings);
    void stop();

private:
    void wait();
    boost::asio::signal_set signals_;
    SettingsControl& settings_;
    CallbackGuard guard_;  // last: revoked first
};

}  // namespace hrr::gateway
