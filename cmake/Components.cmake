# Optional dependencies are detected and reported: a component whose library
# is missing is left out with a line that says what to install, not a failure.

set(HRR_COMPONENT_REPORT "")

function(hrr_component_status name state detail)
  set(HRR_COMPONENT_REPORT "${HRR_COMPONENT_REPORT}\n  ${name}: ${state} ${detail}" PARENT_SCOPE)
endfunction()

macro(hrr_found_status name found needs)
  if(${found})
    hrr_component_status("${name}" "found" "")
  else()
    hrr_component_status("${name}" "MISSING" "(apt-get install ${needs})")
  endif()
endmacro()

macro(hrr_report_components)
  message(STATUS "HRR components:${HRR_COMPONENT_REPORT}")
endmacro()

find_package(GTest QUIET)
find_package(benchmark QUIET)
find_package(MPI QUIET COMPONENTS CXX)
find_package(embree 3 QUIET)


hrr_found_status("GoogleTest" GTest_FOUND "libgtest-dev")
hrr_found_status("Google Benchmark" benchmark_FOUND "libbenchmark-dev")
hrr_found_status("Open MPI" MPI_CXX_FOUND "libopenmpi-dev")
hrr_found_status("Embree 3" embree_FOUND "libembree-dev")
