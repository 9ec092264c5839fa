#include "protocol/session_state.hpp"

#include <algorithm>
#include <string>

#include "protocol/parameter_rules.hpp"

namespace hrr::protocol {
namespace {

ProtocolError unexpected(std::string text) { return {ErrorCode::unexpected_message, std::move(text)}; }
ProtocolError out_of_range(std::string text) { return {ErrorCode::value_out_of_range, std::move(text)}; }

std::uint64_t tile_key(const Tile& t) {
    return (std::uint64_t{t.view_id} << 48) | (std::uint64_t{static_cast<std::uint8_t>(t.layer)} << 32) |
           (std::uint64_t{t.x} << 16) | t.y;
}

}  // namespace

const Hello* SessionState::hello_of(Role role) const {
    const auto& h = role == own_role_ ? own_hello_ : peer_hello_;
    return h ? &*h : nullptr;
}

std::optional<ProtocolError> SessionState::on_send(const Message& message) {
    const auto type = type_of(message);
    const auto role = sender_role(type);
    if (role && *role != own_role_)
        return unexpected(std::string(to_string(type)) + " is not sent by this role");
    return check(own_role_ == Role::client ? from_client_ : from_server_, message, false);
}

std::optional<ProtocolError> SessionState::on_receive(const Message& message) {
    const auto type = type_of(message);
    const auto role = sender_role(type);
    const Role peer = own_role_ == Role::client ? Role::server : Role::client;
    if (role && *role != peer)
        return unexpected(std::string(to_string(type)) + " may not come from the peer's role");
    return check(peer == Role::client ? from_client_ : from_server_, message, true);
}

std::optional<ProtocolError> SessionState::check(Direction& direction, const Message& message, bool received) {
    const auto type = type_of(message);
    if (direction.closed) return unexpected(std::string(to_string(type)) + " after BYE or ERROR");
    if (!direction.hello_seen) {
        // An ERROR may precede HELLO: a side that refuses the connection says why.
        if (type == MessageType::error) {
            direction.closed = true;
            return std::nullopt;
        }
        if (type != MessageType::hello) return unexpected(std::string(to_string(type)) + " before HELLO");
        const auto& hello = std::get<Hello>(message);
        if (hello.role != direction.sender) return unexpected("HELLO announces the same role as this side");
        if (received && (hello.min_version > protocol_version || hello.max_version < protocol_version))
            return ProtocolError{ErrorCode::unsupported_version, "peer speaks versions " + std::to_string(hello.min_version) +
                                                                     ".." + std::to_string(hello.max_version) + ", not 1"};
        direction.hello_seen = true;
        (received ? peer_hello_ : own_hello_) = hello;
        return std::nullopt;
    }
    switch (type) {
        case MessageType::hello: return unexpected("second HELLO");
        case MessageType::error:
        case MessageType::bye: direction.closed = true; return std::nullopt;
        case MessageType::ping:
        case MessageType::pong: return std::nullopt;
        default: break;
    }
    return direction.sender == Role::client ? on_client_message(message) : on_server_message(message);
}

std::optional<ProtocolError> SessionState::on_client_message(const Message& message) {
    if (const auto* request = std::get_if<ViewRequest>(&message)) {
        if (last_request_id_ && request->request_id <= *last_request_id_)
            return out_of_range("VIEW_REQUEST request_id " + std::to_string(request->request_id) +
                                " is not above the previous " + std::to_string(*last_request_id_));
        last_request_id_ = request->request_id;
        return std::nullopt;
    }
    if (const auto* settings = std::get_if<CodecSettings>(&message)) {
        const Hello* server = hello_of(Role::server);
        for (Codec c : {settings->color_codec, settings->depth_codec})
            if (server && (server->codec_caps & (1u << static_cast<unsigned>(c))) == 0)
                return ProtocolError{ErrorCode::codec_unsupported,
                                     std::string("CODEC_SETTINGS asks for ") + to_string(c) + ", which the server cannot encode"};
        // A request already sent may still be rendered with the new settings
        // (they apply to frames rendered after they arrive), so a frame may use
        // the flags of its request's policy or of any later one.
        add_flag_policy(last_request_id_ ? *last_request_id_ + 1 : 0, settings->tile_flags_allowed);
        return std::nullopt;
    }
    if (const auto* parameter = std::get_if<Parameter>(&message)) {
        const ParameterInfo* info = announced_parameter(parameter->parameter_id);
        if (!info)
            return out_of_range("PARAMETER names id " + std::to_string(parameter->parameter_id) +
                                ", which the server did not announce");
        if (auto problem = parameter_value_problem(*info, parameter->value))
            return out_of_range("PARAMETER '" + info->name + "': " + *problem);
        return std::nullopt;
    }
    return std::nullopt;  // LIGHTS, ANIMATION, VARIANT, BOUNDS_REQUEST, POINTER: valid whenever the session is open
}

const ParameterInfo* SessionState::announced_parameter(std::uint16_t parameter_id) const {
    if (parameter_id >= parameters_.size() || !parameters_[parameter_id]) return nullptr;
    return &*parameters_[parameter_id];
}

std::optional<ProtocolError> SessionState::on_parameter_info(const ParameterInfo& info) {
    if (parameter_count_ && *parameter_count_ != info.parameter_count)
        return out_of_range("PARAMETER_INFO parameter_count " + std::to_string(info.parameter_count) + " after " +
                            std::to_string(*parameter_count_));
    parameter_count_ = info.parameter_count;
    if (info.parameter_count == 0) return std::nullopt;
    parameters_.resize(info.parameter_count);
    auto& slot = parameters_[info.parameter_id];
    if (slot && !same_parameter(*slot, info))
        return out_of_range("PARAMETER_INFO changes parameter " + std::to_string(info.parameter_id) + " ('" + slot->name +
                            "') within the connection");
    if (!slot)
        for (const auto& other : parameters_)
            if (other && other->name == info.name)
                return out_of_range("PARAMETER_INFO announces '" + info.name + "' under two ids");
    slot = info;
    return std::nullopt;
}

void SessionState::add_flag_policy(std::uint64_t first_request_id, std::uint8_t flags) {
    // Every earlier policy's frames may now use these flags too.
    for (FlagPolicy& p : flag_policies_) p.flags |= flags;
    flag_policies_.push_back({first_request_id, flags});
    // Neighbours that allow the same flags answer every request alike: one entry
    // serves both. The flags only grow towards older entries, so at most one
    // entry per bit and one more remain, however many settings a peer sends.
    flag_policies_.erase(std::unique(flag_policies_.begin(), flag_policies_.end(),
                                     [](const FlagPolicy& a, const FlagPolicy& b) { return a.flags == b.flags; }),
                         flag_policies_.end());
}

std::uint8_t SessionState::flags_allowed_for(std::uint64_t request_id) const {
    // A request older than every policy may see any of them (settings sent after it).
    std::uint8_t allowed = flag_policies_.empty() ? 0 : flag_policies_.front().flags;
    for (const FlagPolicy& p : flag_policies_) {
        if (p.first_request_id > request_id) break;
        allowed = p.flags;
    }
    return allowed;
}

std::optional<ProtocolError> SessionState::on_server_message(const Message& message) {
    if (const auto* begin = std::get_if<FrameBegin>(&message)) {
        if (frame_) return unexpected("FRAME_BEGIN while frame " + std::to_string(frame_->begin.frame_id) + " is open");
        if (last_frame_id_ && begin->frame_id <= *last_frame_id_)
            return out_of_range("FRAME_BEGIN frame_id " + std::to_string(begin->frame_id) + " is not above the previous " +
                                std::to_string(*last_frame_id_));
        if (!last_request_id_ || begin->request_id > *last_request_id_)
            return out_of_range("FRAME_BEGIN answers request " + std::to_string(begin->request_id) + ", which was never sent");
        if (last_frame_request_id_ && begin->request_id <= *last_frame_request_id_)
            return out_of_range("FRAME_BEGIN answers request " + std::to_string(begin->request_id) + " again or out of order");
        OpenFrame frame;
        frame.begin = *begin;
        frame.flags_allowed = flags_allowed_for(begin->request_id);
        for (const FrameView& v : begin->views) frame.tile_limit += 2ull * v.tiles_x * v.tiles_y;
        last_frame_id_ = begin->frame_id;
        last_frame_request_id_ = begin->request_id;
        // Policies older than the newest one that covers this request can no longer matter.
        while (flag_policies_.size() > 1 && flag_policies_[1].first_request_id <= begin->request_id)
            flag_policies_.erase(flag_policies_.begin());
        frame_ = std::move(frame);
        return std::nullopt;
    }
    if (const auto* tile = std::get_if<Tile>(&message)) {
        if (!frame_) return unexpected("TILE outside a frame");
        if (tile->frame_id != frame_->begin.frame_id)
            return out_of_range("TILE of frame " + std::to_string(tile->frame_id) + " inside frame " +
                                std::to_string(frame_->begin.frame_id));
        const FrameView* view = nullptr;
        for (const FrameView& v : frame_->begin.views)
            if (v.spec.view_id == tile->view_id) view = &v;
        if (!view) return out_of_range("TILE names view " + std::to_string(tile->view_id) + ", which the frame lacks");
        if (std::uint32_t{tile->x} + tile->w > view->spec.width || std::uint32_t{tile->y} + tile->h > view->spec.height)
            return out_of_range("TILE lies outside its view");
        if ((tile->tile_flags & ~frame_->flags_allowed) != 0) return out_of_range("TILE uses a flag the client did not allow");
        const Hello* client = hello_of(Role::client);
        if (client && (client->codec_caps & (1u << static_cast<unsigned>(tile->codec))) == 0)
            return ProtocolError{ErrorCode::codec_unsupported,
                                 std::string("TILE codec ") + to_string(tile->codec) + " is not decodable by the client"};
        if (frame_->tiles >= frame_->tile_limit) return out_of_range("frame has more tiles than its views' grids");
        if (!frame_->tiles_seen.insert(tile_key(*tile)).second) return out_of_range("TILE repeats a tile of this frame");
        ++frame_->tiles;
        return std::nullopt;
    }
    if (const auto* end = std::get_if<FrameEnd>(&message)) {
        if (!frame_) return unexpected("FRAME_END outside a frame");
        if (end->frame_id != frame_->begin.frame_id)
            return out_of_range("FRAME_END of frame " + std::to_string(end->frame_id) + " ends frame " +
                                std::to_string(frame_->begin.frame_id));
        if (end->tile_count != frame_->tiles)
            return out_of_range("FRAME_END counts " + std::to_string(end->tile_count) + " tiles, " +
                                std::to_string(frame_->tiles) + " arrived");
        frame_.reset();
        return std::nullopt;
    }
    if (const auto* info = std::get_if<ParameterInfo>(&message)) return on_parameter_info(*info);
    return std::nullopt;  // BOUNDS, ANIMATION_INFO, VARIANT_INFO: valid whenever the session is open
}

}  // namespace hrr::protocol
