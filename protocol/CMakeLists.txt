# The message layer (no I/O): what the fuzzer and most tests link.
add_library(hrr_protocol
  error.cpp
  messages.cpp
  message_validation.cpp
  parameter_rules.cpp
  message_codec.cpp
  cluster_messages.cpp
  stream_decoder.cpp
  session_state.cpp
)
target_include_directories(hrr_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrr_protocol PUBLIC hrr_common PRIVATE hrr_warnings)

# Tile codecs (no I/O): colour, depth, entropy stage, frame encoder and decoder.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
find_package(zfp REQUIRED)
add_library(hrr_codec
  codec/depth_quant.cpp
  codec/depth_quant_avx2.cpp
  codec/entropy.cpp
  codec/frame_decoder.cpp
  codec/frame_encoder.cpp
  codec/jpeg_codec.cpp
  codec/raw_codecs.cpp
  codec/raw_tile.cpp
  codec/raw_codecs_avx2.cpp
  codec/tile_budget.cpp
  codec/tile_codec.cpp
  codec/zfp_codec.cpp
)
target_link_libraries(hrr_codec PUBLIC hrr_protocol hrr_common PRIVATE PkgConfig::LZ4 PkgConfig::ZSTD PkgConfig::TURBOJPEG zfp::zfp hrr_warnings)
# Codec arithmetic must be the same in every kernel: no fused multiply-adds behind our back.
target_compile_options(hrr_codec PRIVATE -ffp-contract=off)

# The transport: Asio sessions over TCP and TLS.
add_library(hrr_link
  endpoint.cpp
  link_opener.cpp
  session.cpp
  timer_service.cpp
  tls.cpp
)
target_link_libraries(hrr_link PUBLIC hrr_protocol Boost::headers OpenSSL::SSL OpenSSL::Crypto spdlog::spdlog Threads::Threads
                               PRIVATE hrr_warnings)
target_compile_definitions(hrr_link PUBLIC BOOST_ASIO_NO_DEPRECATED)
