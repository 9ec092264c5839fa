# Built with clang (./run fuzz, ./run test): -fsanitize=fuzzer links libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "HRR_BUILD_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
add_executable(fuzz_stream_decoder fuzz_stream_decoder.cpp)
target_link_libraries(fuzz_stream_decoder PRIVATE hrr_protocol hrr_warnings)
target_compile_options(fuzz_stream_decoder PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_stream_decoder PRIVATE -fsanitize=fuzzer)

add_executable(fuzz_tile_decoder fuzz_tile_decoder.cpp)
target_link_libraries(fuzz_tile_decoder PRIVATE hrr_codec hrr_warnings)
target_compile_options(fuzz_tile_decoder PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_tile_decoder PRIVATE -fsanitize=fuzzer)
# Writes the seed corpus in tests/fuzz/corpus/tile_decoder (checked in): an ordinary program.
add_executable(make_tile_corpus make_tile_corpus.cpp)
target_link_libraries(make_tile_corpus PRIVATE hrr_codec hrr_warnings)
