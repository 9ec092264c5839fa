add_library(hrr_common
  math/mat4.cpp
  concurrency/thread_pool.cpp
)
target_include_directories(hrr_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrr_common PRIVATE hrr_warnings)
target_link_libraries(hrr_common PUBLIC Threads::Threads)
