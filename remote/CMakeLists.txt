find_package(ZLIB REQUIRED)
add_library(hrr_scene scene/mesh_loader.cpp scene/procedural_scene.cpp)
target_include_directories(hrr_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrr_scene PUBLIC ZLIB::ZLIB PRIVATE hrr_warnings)

add_library(hrr_render render/view_rays.cpp render/embree_renderer.cpp)
target_link_libraries(hrr_render PUBLIC hrr_scene hrr_codec hrr_common embree PRIVATE hrr_warnings)

# The server half of HRR/1, for any renderer, and the Embree scene behind it.
add_library(hrr_render_server server/request_queue.cpp server/render_server.cpp server/scene_renderer.cpp)
target_link_libraries(hrr_render_server PUBLIC hrr_render hrr_link PRIVATE hrr_warnings)

add_executable(hrr-render-server server/main.cpp)
target_link_libraries(hrr-render-server PRIVATE hrr_render_server hrr_warnings)
