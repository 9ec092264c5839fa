find_package(ZLIB REQUIRED)
add_library(hrr_scene scene/mesh_loader.cpp)
target_include_directories(hrr_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrr_scene PUBLIC ZLIB::ZLIB PRIVATE hrr_warnings)

add_library(hrr_render render/view_rays.cpp render/embree_renderer.cpp)
target_link_libraries(hrr_render PUBLIC hrr_scene hrr_codec hrr_common embree PRIVATE hrr_warnings)
