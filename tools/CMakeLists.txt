add_executable(hrr-probe probe/probe_main.cpp probe/probe_client.cpp probe/test_pattern.cpp)
target_link_libraries(hrr-probe PRIVATE hrr_link hrr_codec hrr_warnings)
