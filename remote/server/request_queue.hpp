#pragma once
// The server's flow control (PROTOCOL.md §3): it renders the newest request it
// has and drops ("spoils") the ones it has not started. Together with each
// request it keeps the settings in force when rendering starts, because
// settings apply to frames rendered after they arrive. Thread-safe; the render
// thread blocks in next() without spinning.

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "protocol/messages.hpp"

namespace hrr::remote {

struct RenderJob {
    std::uint64_t generation = 0;  // which client connection asked
    protocol::ViewRequest request;
    protocol::CodecSettings settings;
    std::vector<protocol::Light> lights;
    std::int32_t timestep = 0;  // resolved: the request's, or the current one for −1
    std::vector<std::pair<std::string, bool>> variant_changes;  // to apply before rendering
    std::vector<protocol::Parameter> parameter_changes;          // likewise, each id once
};

class RequestQueue {
public:
    void push(protocol::ViewRequest request, std::uint64_t generation);
    // A new client: nothing pending, default settings and lights, timestep 0.
    void reset();
    void set_settings(const protocol::CodecSettings& settings);
    void set_lights(std::vector<protocol::Light> lights);
    void set_timestep(std::int32_t timestep);
    void set_variant(std::string name, bool visible);
    // A PARAMETER the session has judged against the announcement.
    void set_parameter(const protocol::Parameter& parameter);
    // A request whose frame was dropped (the link had no room): pending again
    // unless a newer one already is. True when it was put back.
    bool requeue(protocol::ViewRequest request, std::uint64_t generation);

    // Blocks until a request is pending or close() was called (then nullopt).
    std::optional<RenderJob> next();
    void close();

    std::uint64_t spoiled() const;
    std::int32_t timestep() const;

private:
    mutable std::mutex mutex_;
    std::condition_variable ready_;
    std::optional<protocol::ViewRequest> pending_;
    std::uint64_t pending_generation_ = 0;
    protocol::CodecSettings settings_;
    std::vector<protocol::Light> lights_;
    std::int32_t timestep_ = 0;
    std::vector<std::pair<std::string, bool>> variant_changes_;
    std::vector<protocol::Parameter> parameter_changes_;
    std::uint64_t spoiled_ = 0;
    bool closed_ = false;
};

}  // namespace hrr::remote
