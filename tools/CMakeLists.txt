add_executable(hrr-probe probe/probe_main.cpp probe/test_pattern.cpp)
target_link_libraries(hrr-probe PRIVATE hrr_link hrr_warnings)
