#pragma once
// The probe server's picture: a colour gradient with a disc of surface on
// background, split into raw RGBA8 and F32 tiles. It exercises every part of
// the frame path (tiles, BACKGROUND flags, both depth conventions) without a
// renderer, so a link can be checked before any real server exists.

#include <vector>

#include "protocol/messages.hpp"

namespace hrr::probe {

// FRAME_BEGIN, the tiles, FRAME_END of one frame answering `request`.
std::vector<protocol::Message> test_pattern_frame(std::uint64_t frame_id, const protocol::ViewRequest& request,
                                                  const protocol::CodecSettings& settings);

}  // namespace hrr::probe
