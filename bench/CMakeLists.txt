if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: benchmarks are left out (apt-get install libbenchmark-dev)")
  return()
endif()
pkg_check_modules(BENCH_LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(BENCH_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(BENCH_TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)

add_library(hrr_bench_inputs STATIC bench_inputs.cpp)
target_link_libraries(hrr_bench_inputs PUBLIC hrr_protocol hrr_common PRIVATE hrr_warnings)

if(TARGET hrr_render)
  target_sources(hrr_bench_inputs PRIVATE cfd_input.cpp)
  target_link_libraries(hrr_bench_inputs PUBLIC hrr_render)
  target_compile_definitions(hrr_bench_inputs PUBLIC HRR_BENCH_HAVE_RENDERER=1)
endif()

# The benches that stand for a display system ask with its codec settings (gateway/codec_settings.hpp).
if(TARGET hrr_gateway_logic)
  add_executable(codec_bench codec_bench.cpp)
  target_link_libraries(codec_bench PRIVATE hrr_bench_inputs hrr_codec hrr_gateway_logic benchmark::benchmark
                                            PkgConfig::BENCH_LZ4 PkgConfig::BENCH_ZSTD PkgConfig::BENCH_TURBOJPEG hrr_warnings)
endif()

if(TARGET hrr_render_server AND TARGET hrr_gateway_logic)
  add_executable(render_bench render_bench.cpp)
  target_link_libraries(render_bench PRIVATE hrr_bench_inputs hrr_render_server hrr_gateway_logic benchmark::benchmark hrr_warnings)
endif()

# Reprojection's error against its run time, against ray-cast ground truth.
if(TARGET hrr_render AND TARGET hrr_displaynode_core)
  add_executable(reproject_bench reproject_bench.cpp)
  target_link_libraries(reproject_bench PRIVATE hrr_bench_inputs hrr_displaynode_core hrr_warnings)
  if(TARGET hrr_render_server)
    add_executable(walls_bench walls_bench.cpp)
    target_link_libraries(walls_bench PRIVATE hrr_render_server hrr_displaynode_core hrr_views hrr_warnings)
  endif()
  if(TARGET hrr_displaynode_gl)
    add_executable(gl_reproject_bench gl_reproject_bench.cpp)
    target_link_libraries(gl_reproject_bench PRIVATE hrr_bench_inputs hrr_displaynode_gl hrr_warnings)
  endif()
endif()

# The gateway's fan-out against raw MPI, over real ranks (./run bench runs it with mpirun).
if(TARGET hrr_gateway_mpi AND TARGET hrr_displaynode_mpi)
  add_executable(fanout_bench fanout_bench.cpp)
  target_link_libraries(fanout_bench PRIVATE hrr_bench_inputs hrr_codec hrr_gateway_mpi hrr_displaynode_mpi hrr_warnings)
endif()
