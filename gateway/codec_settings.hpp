#pragma once
// The display system's codec settings in HRR/1's words (PROTOCOL.md CODEC_SETTINGS), from the config's
// `codecs`: what the gateway sends on every connect. Tools and benchmarks that stand for a display system
// ask with display_codec_settings(), so that none of them keeps a copy of the defaults.

#include "common/config/cluster_config.hpp"
#include "protocol/messages.hpp"

namespace hrr::gateway {

protocol::CodecSettings codec_settings(const config::CodecConfig& codecs);
// The settings of the config's defaults: JPEG q90 4:4:4, QUANT24 + LZ4, background and unchanged tiles left out.
protocol::CodecSettings display_codec_settings();

}  // namespace hrr::gateway
