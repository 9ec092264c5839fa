# Built with clang (./run fuzz, ./run test): -fsanitize=fuzzer links libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "HRR_BUILD_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
# hrr_fuzz_target(name libraries...): fuzz_<name>.cpp, seeded from tests/fuzz/corpus/<name>/.
function(hrr_fuzz_target name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN} hrr_warnings)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()
hrr_fuzz_target(stream_decoder hrr_protocol)
hrr_fuzz_target(tile_decoder hrr_codec)
hrr_fuzz_target(config hrr_config)
hrr_fuzz_target(tracking hrr_gateway_logic)
hrr_fuzz_target(cluster_message hrr_protocol)
hrr_fuzz_target(http_request hrr_gateway_daemon)

# Writes the seed corpus in tests/fuzz/corpus/tile_decoder (checked in): an ordinary program.
add_executable(make_tile_corpus make_tile_corpus.cpp)
target_link_libraries(make_tile_corpus PRIVATE hrr_codec hrr_warnings)
# Writes the seed corpus in tests/fuzz/corpus/cluster_message (checked in).
add_executable(make_cluster_corpus make_cluster_corpus.cpp ${PROJECT_SOURCE_DIR}/tests/support/protocol_samples.cpp)
target_include_directories(make_cluster_corpus PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(make_cluster_corpus PRIVATE HRR_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
target_link_libraries(make_cluster_corpus PRIVATE hrr_protocol hrr_warnings)
