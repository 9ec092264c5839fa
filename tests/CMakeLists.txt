if(NOT GTest_FOUND)
  message(FATAL_ERROR "GoogleTest not found: apt-get install libgtest-dev (./run does this)")
endif()
include(GoogleTest)

add_library(hrr_test_support STATIC
  support/protocol_samples.cpp
  support/tls_certificates.cpp
)
target_link_libraries(hrr_test_support PUBLIC hrr_protocol OpenSSL::Crypto PRIVATE hrr_warnings)
target_compile_definitions(hrr_test_support PUBLIC HRR_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# One executable per concept, so a failure names its part.
function(hrr_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE hrr_test_support GTest::gtest_main hrr_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS unit TIMEOUT 60)
endfunction()

hrr_unit_test(test_mat4 unit/common/test_mat4.cpp)
hrr_unit_test(test_golden_vectors unit/protocol/test_golden_vectors.cpp)
hrr_unit_test(test_message_roundtrip unit/protocol/test_message_roundtrip.cpp)
hrr_unit_test(test_validation_rules unit/protocol/test_validation_rules.cpp)
hrr_unit_test(test_stream_decoder unit/protocol/test_stream_decoder.cpp)
hrr_unit_test(test_session_state unit/protocol/test_session_state.cpp)
hrr_unit_test(test_session_loopback unit/protocol/test_session_loopback.cpp)
target_link_libraries(test_session_loopback PRIVATE hrr_link)

hrr_unit_test(test_thread_pool unit/common/test_thread_pool.cpp)
hrr_unit_test(test_depth_quant unit/codec/test_depth_quant.cpp)
target_link_libraries(test_depth_quant PRIVATE hrr_codec)
hrr_unit_test(test_tile_codecs unit/codec/test_tile_codecs.cpp)
target_link_libraries(test_tile_codecs PRIVATE hrr_codec)
hrr_unit_test(test_frame_codec unit/codec/test_frame_codec.cpp)
target_link_libraries(test_frame_codec PRIVATE hrr_codec)
if(TARGET hrr_render)
  hrr_unit_test(test_mesh_loader unit/remote/test_mesh_loader.cpp)
  target_link_libraries(test_mesh_loader PRIVATE hrr_scene)
  hrr_unit_test(test_view_rays unit/remote/test_view_rays.cpp)
  target_link_libraries(test_view_rays PRIVATE hrr_render)
  hrr_unit_test(test_embree_renderer unit/remote/test_embree_renderer.cpp)
  target_link_libraries(test_embree_renderer PRIVATE hrr_render)
endif()
