add_library(hrr_scene scene/procedural_scene.cpp)
target_include_directories(hrr_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hrr_scene PUBLIC hrr_mesh PRIVATE hrr_warnings)

add_library(hrr_render render/view_rays.cpp render/embree_renderer.cpp)
target_link_libraries(hrr_render PUBLIC hrr_scene hrr_codec hrr_common embree PRIVATE hrr_views hrr_warnings)

# The server half of HRR/1, for any renderer, and the Embree scene behind it.
add_library(hrr_render_server server/request_queue.cpp server/render_server.cpp server/scene_renderer.cpp)
target_link_libraries(hrr_render_server PUBLIC hrr_render hrr_link PRIVATE hrr_warnings)

# Sort-last rendering over MPI ranks (--mpi), where Open MPI is there.
if(MPI_CXX_FOUND)
  add_library(hrr_sort_last server/sort_last.cpp)
  target_link_libraries(hrr_sort_last PUBLIC hrr_render_server MPI::MPI_CXX PRIVATE hrr_warnings)
endif()

add_executable(hrr-render-server server/main.cpp)
target_link_libraries(hrr-render-server PRIVATE hrr_render_server hrr_warnings)
if(TARGET hrr_sort_last)
  target_link_libraries(hrr-render-server PRIVATE hrr_sort_last)
  target_compile_definitions(hrr-render-server PRIVATE HRR_HAVE_MPI=1)
endif()
