# The display node, by stage: receive (its link to the gateway), store (frames decoded and kept, the
# agreement on which one is shown, the swap barrier), reproject (CPU, and GL in reproject/gl), present
# (where screens go, the swap log); node_agent.* runs them, a tick at a time.
add_library(hrr_displaynode_core
  receive/node_link.cpp
  store/frame_decoder.cpp
  store/frame_store.cpp
  store/decode_thread.cpp
  store/frame_agreement.cpp
  store/swap_barrier.cpp
  reproject/reprojection.cpp
  reproject/eye_reprojection.cpp
  reproject/cut_away.cpp
  reproject/hole_fill.cpp
  reproject/triangle_raster.cpp
  reproject/local_layer.cpp
  reproject/screen_drawing.cpp
  menu/menu_texture.cpp
  menu/menu_overlay.cpp
  present/presenter.cpp
  present/swap_log.cpp
  node_agent.cpp
)
target_link_libraries(hrr_displaynode_core PUBLIC hrr_views hrr_codec hrr_protocol hrr_common hrr_mesh hrr_config PRIVATE Freetype::Freetype spdlog::spdlog hrr_warnings)
# The menu's text: DejaVu Sans (fonts-dejavu-core), where Debian puts it; without it the menu is drawn without text.
find_file(HRR_MENU_FONT DejaVuSans.ttf PATHS /usr/share/fonts/truetype/dejavu NO_DEFAULT_PATH)
if(HRR_MENU_FONT)
  set_source_files_properties(menu/menu_texture.cpp PROPERTIES COMPILE_DEFINITIONS "HRR_MENU_FONT=\"${HRR_MENU_FONT}\"")
else()
  message(WARNING "DejaVuSans.ttf not found (apt-get install fonts-dejavu-core): the wand's menu is drawn without its text")
endif()
# Reprojection's row projection and the rasteriser's flat runs are written for the vectoriser; GCC's -O2 cost model ("very cheap") will not
# take a loop that needs a check for overlapping rows, which this one does, once a row.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(reproject/reprojection.cpp reproject/triangle_raster.cpp PROPERTIES COMPILE_OPTIONS -fvect-cost-model=dynamic)
endif()

# The GPU path: OpenGL 4.5 core through EGL, headless on Mesa's surfaceless platform (llvmpipe where there
# is no GPU). Built where the GL packages are (./run installs them), left out cleanly where not.
find_package(OpenGL COMPONENTS OpenGL EGL)
if(OpenGL_OpenGL_FOUND AND OpenGL_EGL_FOUND)
  add_library(hrr_displaynode_gl reproject/gl/headless_gl.cpp reproject/gl/gl_program.cpp reproject/gl/gl_view_layers.cpp
                                 reproject/gl/gl_reprojector.cpp reproject/gl/gl_frame_uploader.cpp reproject/gl/gl_eye_reprojection.cpp)
  target_link_libraries(hrr_displaynode_gl PUBLIC hrr_displaynode_core PRIVATE OpenGL::OpenGL OpenGL::EGL hrr_warnings)
  # Windows on monitors (GLFW), where its package is.
  find_package(glfw3 3.3 QUIET)
  if(glfw3_FOUND)
    add_library(hrr_displaynode_window present/window_presenter.cpp)
    target_link_libraries(hrr_displaynode_window PUBLIC hrr_displaynode_gl PRIVATE glfw OpenGL::OpenGL spdlog::spdlog hrr_warnings)
  else()
    message(STATUS "GLFW not found: display.backend gl draws headless only, no windows (apt-get install libglfw3-dev)")
  endif()
else()
  message(STATUS "OpenGL or EGL not found: the GL path of the display node is left out (apt-get install libgl-dev libegl-dev libopengl-dev)")
endif()

# Its end of the cluster's MPI link, and the swap barrier over MPI.
if(TARGET hrr_cluster_mpi)
  add_library(hrr_displaynode_mpi receive/receiver.cpp receive/screen_image_sender.cpp receive/mpi_node_link.cpp store/mpi_swap_barrier.cpp)
  target_link_libraries(hrr_displaynode_mpi PUBLIC hrr_displaynode_core hrr_cluster_mpi hrr_protocol spdlog::spdlog PRIVATE hrr_warnings)
endif()

# The binary: the agent on MPI's link and barrier.
if(TARGET hrr_displaynode_mpi)
  add_executable(hrr-displaynode main.cpp)
  target_link_libraries(hrr-displaynode PRIVATE hrr_displaynode_mpi hrr_warnings)
  if(TARGET hrr_displaynode_gl)
    target_link_libraries(hrr-displaynode PRIVATE hrr_displaynode_gl)
    target_compile_definitions(hrr-displaynode PRIVATE HRR_HAVE_GL=1)
  endif()
  if(TARGET hrr_displaynode_window)
    target_link_libraries(hrr-displaynode PRIVATE hrr_displaynode_window)
    target_compile_definitions(hrr-displaynode PRIVATE HRR_HAVE_WINDOWS=1)
  endif()
endif()
