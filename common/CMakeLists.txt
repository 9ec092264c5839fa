add_library(hrr_common
  math/mat4.cpp
  concurrency/thread_pool.cpp
  math/camera.cpp
  image/png_writer.cpp
)
target_include_directories(hrr_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrr_common PRIVATE hrr_warnings)
target_link_libraries(hrr_common PUBLIC Threads::Threads)
find_package(PNG REQUIRED)
target_link_libraries(hrr_common PUBLIC PNG::PNG)
