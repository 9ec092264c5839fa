#include "gateway/codec_settings.hpp"

namespace hrr::gateway {

using namespace protocol;

protocol::CodecSettings codec_settings(const config::CodecConfig& c) {
    CodecSettings s;
    s.color_codec = c.color == config::ColorCodec::jpeg ? Codec::jpeg : Codec::rgba8;
    auto entropy = [](config::EntropyStage e) { return e == config::EntropyStage::lz4 ? Entropy::lz4 : e == config::EntropyStage::zstd ? Entropy::zstd : Entropy::none; };
    s.color_entropy = entropy(c.color_entropy);
    s.depth_entropy = entropy(c.depth_entropy);
    s.jpeg_quality = std::uint8_t(c.jpeg_quality);
    s.jpeg_subsampling = c.jpeg_subsampling == config::JpegSubsampling::s420   ? JpegSubsampling::s420
                         : c.jpeg_subsampling == config::JpegSubsampling::s422 ? JpegSubsampling::s422
                                                                               : JpegSubsampling::s444;
    switch (c.depth) {
        case config::DepthCodec::f32: s.depth_codec = Codec::f32; break;
        case config::DepthCodec::u24: s.depth_codec = Codec::u24; break;
        case config::DepthCodec::quant24: s.depth_codec = Codec::quant24; break;
        case config::DepthCodec::quant16: s.depth_codec = Codec::quant16; break;
        case config::DepthCodec::zfp: s.depth_codec = Codec::zfp; break;
    }
    s.zfp_parameter = c.zfp_parameter;
    s.tile_size = std::uint16_t(c.tile_size);
    s.tile_flags_allowed = std::uint8_t((c.leave_out_background ? tile_flag::background : 0) | (c.leave_out_unchanged ? tile_flag::unchanged : 0));
    return s;
}

protocol::CodecSettings display_codec_settings() { return codec_settings(config::CodecConfig{}); }

}  // namespace hrr::gateway
