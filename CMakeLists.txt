cmake_minimum_required(VERSION 3.25)
project(hrr_gateway VERSION 0.1.0 DESCRIPTION "Hybrid remote rendering gateway for display clusters" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Components build separately: a head node needs no Embree, a render node no MPI.
option(HRR_BUILD_GATEWAY "Build hrr-gateway (head node)" ON)
option(HRR_BUILD_DISPLAYNODE "Build hrr-displaynode (display nodes)" ON)
option(HRR_BUILD_REMOTE "Build hrr-render-server (needs Embree)" ON)
option(HRR_BUILD_TOOLS "Build hrr-probe and other tools" ON)
option(HRR_BUILD_TESTS "Build the tests" ON)
option(HRR_BUILD_BENCH "Build the benchmarks" ON)
option(HRR_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
set(HRR_SANITIZE "" CACHE STRING "Sanitizers for our code, e.g. address,undefined")

# Warnings are errors on our own code only, never on the libraries' headers.
add_library(hrr_warnings INTERFACE)
target_compile_options(hrr_warnings INTERFACE -Wall -Wextra -Werror)

if(HRR_SANITIZE)
  add_compile_options(-fsanitize=${HRR_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${HRR_SANITIZE})
endif()

find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

include(cmake/Components.cmake)

add_subdirectory(common)
add_subdirectory(protocol)
if(HRR_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(HRR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HRR_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

hrr_report_components()
