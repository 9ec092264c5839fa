#pragma once
// The HRR/1 conversation as a state machine (PROTOCOL.md §2–§3): HELLO first,
// roles, increasing ids, tiles only inside their frame and view, tile counts,
// allowed flags and codecs. No I/O. One object per connection sees both
// directions: what this side sends is checked by the same rules as what it
// receives, so our own server and gateway can never put a message on the wire
// that a conforming peer would have to refuse.

#include <cstdint>
#include <optional>
#include <unordered_set>
#include <vector>

#include "protocol/messages.hpp"

namespace hrr::protocol {

class SessionState {
public:
    explicit SessionState(Role own_role) : own_role_(own_role) {}

    // nullopt: the message is allowed now, and the state has moved on.
    std::optional<ProtocolError> on_send(const Message& message);
    std::optional<ProtocolError> on_receive(const Message& message);

    Role own_role() const { return own_role_; }
    bool handshake_done() const { return own_hello_ && peer_hello_; }
    const std::optional<Hello>& own_hello() const { return own_hello_; }
    const std::optional<Hello>& peer_hello() const { return peer_hello_; }
    bool in_frame() const { return frame_.has_value(); }
    // The limit the peer announced for what we send it.
    std::uint32_t peer_max_payload() const { return peer_hello_ ? peer_hello_->max_payload : default_max_payload; }
    // How much flag history this side keeps (bounded, whatever the peer sends).
    std::size_t flag_policy_count() const { return flag_policies_.size(); }
    // What the server announced (PARAMETER_INFO), by id, with the value it last
    // confirmed; nullptr for an id not announced (yet).
    const ParameterInfo* announced_parameter(std::uint16_t parameter_id) const;

private:
    struct Direction {
        Role sender;
        bool hello_seen = false;
        bool closed = false;  // BYE or ERROR was sent: nothing may follow
    };
    struct OpenFrame {
        FrameBegin begin;
        std::uint8_t flags_allowed = 0;
        std::uint32_t tiles = 0;
        std::uint64_t tile_limit = 0;
        std::unordered_set<std::uint64_t> tiles_seen;
    };
    // Flags a frame may use when it answers a request from first_request_id on
    // (up to the next policy's): those of the settings in force then, and of
    // every settings sent after them.
    struct FlagPolicy {
        std::uint64_t first_request_id;
        std::uint8_t flags;
    };

    std::optional<ProtocolError> check(Direction& direction, const Message& message, bool received);
    std::optional<ProtocolError> on_client_message(const Message& message);
    std::optional<ProtocolError> on_server_message(const Message& message);
    std::optional<ProtocolError> on_parameter_info(const ParameterInfo& info);
    void add_flag_policy(std::uint64_t first_request_id, std::uint8_t flags);
    std::uint8_t flags_allowed_for(std::uint64_t request_id) const;
    const Hello* hello_of(Role role) const;

    Role own_role_;
    Direction from_client_{Role::client};
    Direction from_server_{Role::server};
    std::optional<Hello> own_hello_;
    std::optional<Hello> peer_hello_;

    std::optional<std::uint64_t> last_request_id_;
    std::vector<FlagPolicy> flag_policies_;
    std::optional<std::uint64_t> last_frame_id_;
    std::optional<std::uint64_t> last_frame_request_id_;
    std::optional<OpenFrame> frame_;
    // Sized by the first PARAMETER_INFO's parameter_count (at most 256).
    std::optional<std::uint16_t> parameter_count_;
    std::vector<std::optional<ParameterInfo>> parameters_;
};

}  // namespace hrr::protocol
