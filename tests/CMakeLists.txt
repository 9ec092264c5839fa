if(NOT GTest_FOUND)
  message(FATAL_ERROR "GoogleTest not found: apt-get install libgtest-dev (./run does this)")
endif()
include(GoogleTest)

# The tests' own code with line tables only (-g1, as the sanitizer builds have it): a failure's stack still
# names file:line, and their big TUs (Asio, gtest) compile about a quarter faster than with -g (31 s against
# 42 s for test_gateway_core.cpp). The product's code keeps full debug info, for the benchmarks' profiles.
add_compile_options($<$<CONFIG:RelWithDebInfo>:-g1>)

add_library(hrr_test_support STATIC
  support/protocol_samples.cpp
  support/tls_certificates.cpp
)
target_link_libraries(hrr_test_support PUBLIC hrr_protocol OpenSSL::Crypto PRIVATE hrr_warnings)
target_compile_definitions(hrr_test_support PUBLIC HRR_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

# One executable per concept, so a failure names its part.
# hrr_gtest(label name sources... [LIBS libraries...] [ENVIRONMENT ...])
function(hrr_gtest label name)
  cmake_parse_arguments(PARSE_ARGV 2 TEST "" "" "LIBS;ENVIRONMENT")
  add_executable(${name} ${TEST_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE hrr_test_support GTest::gtest_main hrr_warnings ${TEST_LIBS})
  if(TEST_ENVIRONMENT)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS ${label} TIMEOUT 60 ENVIRONMENT "${TEST_ENVIRONMENT}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS ${label} TIMEOUT 60)
  endif()
endfunction()
# Unit tests: one part, no sockets, no processes (tests/unit).
function(hrr_unit_test name)
  hrr_gtest(unit ${name} ${ARGN})
endfunction()
# Tests over real TCP and TLS on 127.0.0.1 (tests/loopback): a part and its peers, their timeouts on a
# clock of the test's own where they are the subject.
function(hrr_loopback_test name)
  hrr_gtest(loopback ${name} ${ARGN})
endfunction()

# Every command-line and job test is judged by its exit status and its output together
# (support/judge.py): ctest's PASS_REGULAR_EXPRESSION alone ignores the exit status, so a sanitizer's
# report or a crash after the success line would pass.
find_program(HRR_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(HRR_JUDGE ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/support/judge.py)
# hrr_judged_test(name exit-status expected-output-regex command...)
function(hrr_judged_test name exit_status expect)
  add_test(NAME ${name} COMMAND ${HRR_JUDGE} --exit ${exit_status} --expect=${expect} -- ${ARGN})
endfunction()

hrr_unit_test(test_mat4 unit/common/test_mat4.cpp)
hrr_unit_test(test_off_axis unit/common/test_off_axis.cpp)
hrr_unit_test(test_golden_vectors unit/protocol/test_golden_vectors.cpp)
hrr_unit_test(test_message_roundtrip unit/protocol/test_message_roundtrip.cpp)
hrr_unit_test(test_validation_rules unit/protocol/test_validation_rules.cpp)
hrr_unit_test(test_stream_decoder unit/protocol/test_stream_decoder.cpp)
hrr_unit_test(test_session_state unit/protocol/test_session_state.cpp)
hrr_unit_test(test_cluster_messages unit/protocol/test_cluster_messages.cpp)
hrr_loopback_test(test_session_loopback loopback/test_session_loopback.cpp LIBS hrr_link)

hrr_unit_test(test_thread_pool unit/common/test_thread_pool.cpp)
hrr_unit_test(test_view_planner unit/views/test_view_planner.cpp LIBS hrr_views)
hrr_unit_test(test_navigation unit/views/test_navigation.cpp LIBS hrr_views)
hrr_unit_test(test_menu_panel unit/views/test_menu_panel.cpp LIBS hrr_views)
hrr_unit_test(test_pose_prediction unit/views/test_pose_prediction.cpp LIBS hrr_views)
hrr_unit_test(test_huge_pages unit/common/test_huge_pages.cpp LIBS hrr_common)
if(TARGET hrr_relay)
  hrr_unit_test(test_link_shaping unit/tools/test_link_shaping.cpp LIBS hrr_relay)
endif()
if(TARGET hrr_gateway_logic)
  hrr_unit_test(test_router unit/gateway/test_router.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_backoff unit/gateway/test_backoff.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_frame_assembler unit/gateway/test_frame_assembler.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_node_queue unit/gateway/test_node_queue.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_tile_continuity unit/gateway/test_tile_continuity.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_rate_meter unit/gateway/test_rate_meter.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_request_policy unit/gateway/test_request_policy.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_in_flight_target unit/gateway/test_in_flight_target.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_request_loop unit/gateway/test_request_loop.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_motion_to_photon unit/gateway/test_motion_to_photon.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_wand_menu unit/gateway/test_wand_menu.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_remote_parameters unit/gateway/test_remote_parameters.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_wand_outputs unit/gateway/test_wand_outputs.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_codec_policy unit/gateway/test_codec_policy.cpp LIBS hrr_gateway_logic)
  hrr_unit_test(test_tracking_parsers unit/gateway/test_tracking_parsers.cpp LIBS hrr_gateway_logic)
endif()
if(TARGET hrr_displaynode_gl)
  hrr_unit_test(test_gl_reprojection unit/displaynode/test_gl_reprojection.cpp LIBS hrr_displaynode_gl)
endif()
# Windows, on a display server of the test's own (Xvfb: ./run installs it).
find_program(HRR_XVFB Xvfb)
if(TARGET hrr_displaynode_window AND HRR_XVFB)
  # Mesa's GLX driver leaves 5 KB of strdup'd strings at exit, in a module it has unloaded by then (LeakSanitizer
  # cannot name it, so no suppression can): leaks are looked for in every other test, not these.
  hrr_unit_test(test_window_presenter unit/displaynode/test_window_presenter.cpp LIBS hrr_displaynode_window
                ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  target_compile_definitions(test_window_presenter PRIVATE HRR_XVFB="${HRR_XVFB}" HRR_CAVE_CONFIG="${PROJECT_SOURCE_DIR}/config/cave-10+1.json")
elseif(TARGET hrr_displaynode_window)
  message(STATUS "Xvfb not found: the window tests are left out (apt-get install xvfb)")
endif()
hrr_unit_test(test_callback_guard unit/common/test_callback_guard.cpp)
hrr_unit_test(test_log_throttle unit/common/test_log_throttle.cpp)
hrr_unit_test(test_config unit/common/test_config.cpp LIBS hrr_config)
hrr_unit_test(test_depth_quant unit/codec/test_depth_quant.cpp LIBS hrr_codec)
hrr_unit_test(test_quant_golden unit/codec/test_quant_golden.cpp LIBS hrr_codec)
hrr_unit_test(test_tile_codecs unit/codec/test_tile_codecs.cpp LIBS hrr_codec)
hrr_unit_test(test_frame_codec unit/codec/test_frame_codec.cpp LIBS hrr_codec)
hrr_unit_test(test_mesh_loader unit/common/test_mesh_loader.cpp LIBS hrr_mesh)
if(TARGET hrr_render)
  hrr_unit_test(test_view_rays unit/remote/test_view_rays.cpp LIBS hrr_render)
  hrr_unit_test(test_embree_renderer unit/remote/test_embree_renderer.cpp LIBS hrr_render)
endif()
if(TARGET hrr_gateway_daemon)
  hrr_loopback_test(test_status_server loopback/test_status_server.cpp LIBS hrr_gateway_daemon)
  hrr_unit_test(test_status_routes unit/gateway/test_status_routes.cpp LIBS hrr_gateway_daemon)
  hrr_unit_test(test_settings_control unit/gateway/test_settings_control.cpp LIBS hrr_gateway_daemon)
  hrr_unit_test(test_metrics_text unit/gateway/test_metrics_text.cpp LIBS hrr_gateway_daemon)
endif()
if(TARGET hrr_launch)
  hrr_unit_test(test_launch unit/gateway/test_launch.cpp LIBS hrr_launch)
endif()
if(TARGET hrr_render_server AND TARGET hrr_gateway_daemon)
  hrr_loopback_test(test_gateway_core loopback/test_gateway_core.cpp LIBS hrr_gateway_daemon hrr_render_server)
endif()
if(TARGET hrr_render_server)
  hrr_loopback_test(test_render_server loopback/test_render_server.cpp LIBS hrr_render_server)
  hrr_loopback_test(test_server_admission loopback/test_server_admission.cpp LIBS hrr_render_server)
  hrr_unit_test(test_send_pacing unit/remote/test_send_pacing.cpp LIBS hrr_render_server)
endif()

# Command lines: bad input gets a clear message and exit code 2, --help documents every option.
if(TARGET hrr-render-server)
  hrr_judged_test(cli.render_server_rejects_a_bad_number 2 "--threads zero is not a number in 1..1024" $<TARGET_FILE:hrr-render-server> --listen 127.0.0.1:0 --threads zero)
  set_tests_properties(cli.render_server_rejects_a_bad_number PROPERTIES LABELS cli)
  hrr_judged_test(cli.render_server_needs_one_endpoint 2 "exactly one of --listen and --connect" $<TARGET_FILE:hrr-render-server> --scene x.obj)
  set_tests_properties(cli.render_server_needs_one_endpoint PROPERTIES LABELS cli)
  hrr_judged_test(cli.render_server_reports_an_unreadable_scene 1 "cannot open /nonexistent/bike.obj" $<TARGET_FILE:hrr-render-server> --listen 127.0.0.1:0 --scene /nonexistent/bike.obj)
  set_tests_properties(cli.render_server_reports_an_unreadable_scene PROPERTIES LABELS cli)
  hrr_judged_test(cli.render_server_says_bye_on_sigterm 0 "BYE received. the server exited 0" ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/says_bye_on_sigterm.py $<TARGET_FILE:hrr-render-server>)
  set_tests_properties(cli.render_server_says_bye_on_sigterm PROPERTIES LABELS cli TIMEOUT 60)
  hrr_judged_test(cli.render_server_rejects_a_zero_budget 2 "--max-request-pixels 0 is not a number in 1\\.\\." $<TARGET_FILE:hrr-render-server> --listen 127.0.0.1:0 --max-request-pixels 0)
  set_tests_properties(cli.render_server_rejects_a_zero_budget PROPERTIES LABELS cli)
  hrr_judged_test(cli.render_server_help 0 "--tls-ca FILE" $<TARGET_FILE:hrr-render-server> --help)
  set_tests_properties(cli.render_server_help PROPERTIES LABELS cli)
endif()
if(TARGET hrr-gateway)
  set(HRR_DISPLAYNODE_FOR_TESTS "")
  if(TARGET hrr-displaynode)
    set(HRR_DISPLAYNODE_FOR_TESTS $<TARGET_FILE:hrr-displaynode>)
  endif()
  hrr_judged_test(cli.gateway_config_commands 0 "gateway config commands: ok" bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/gateway_config.sh $<TARGET_FILE:hrr-gateway>
                                                   ${CMAKE_CURRENT_SOURCE_DIR}/data/configs/broken_cave.json ${HRR_DISPLAYNODE_FOR_TESTS})
  set_tests_properties(cli.gateway_config_commands PROPERTIES LABELS cli)
  # docs/configuration.md, the operator's reference installed with the programs, names every key the loader writes and none it refuses.
  hrr_judged_test(cli.configuration_reference_matches_the_loader 0 "configuration reference: all [0-9]+ keys"
                  ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/configuration_doc.py $<TARGET_FILE:hrr-gateway> ${PROJECT_SOURCE_DIR}/docs/configuration.md)
  set_tests_properties(cli.configuration_reference_matches_the_loader PROPERTIES LABELS cli)
  hrr_judged_test(cli.gateway_help 0 "--print-default-config" $<TARGET_FILE:hrr-gateway> --help)
  set_tests_properties(cli.gateway_help PROPERTIES LABELS cli)
  hrr_judged_test(cli.gateway_refuses_an_unknown_log_level 2 "--log-level verbose is not one of trace" $<TARGET_FILE:hrr-gateway> --log-level verbose --check-config x.json)
  set_tests_properties(cli.gateway_refuses_an_unknown_log_level PROPERTIES LABELS cli)
  hrr_judged_test(cli.gateway_needs_one_mode 2 "give one of --config, --check-config and --print-default-config" $<TARGET_FILE:hrr-gateway> --log-level info)
  set_tests_properties(cli.gateway_needs_one_mode PROPERTIES LABELS cli)
endif()
if(TARGET hrr-gateway AND TARGET hrr-launch)
  hrr_judged_test(cli.example_configs_are_valid_and_launchable 0 "example configs: ok" bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/example_configs.sh $<TARGET_FILE:hrr-gateway> $<TARGET_FILE:hrr-launch>
                   ${PROJECT_SOURCE_DIR}/config ${CMAKE_CURRENT_SOURCE_DIR}/data/configs/broken_cave.json
                   ${PROJECT_BINARY_DIR}/systemd/build-tree/hrr-gateway.service)
  set_tests_properties(cli.example_configs_are_valid_and_launchable PROPERTIES LABELS cli)
  hrr_judged_test(cli.install_puts_programs_unit_and_configs_in_place 0 "install tree: ok" bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/install_tree.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(cli.install_puts_programs_unit_and_configs_in_place PROPERTIES LABELS cli)
endif()
if(TARGET hrr-probe)
  hrr_judged_test(cli.probe_rejects_an_unknown_codec 2 "'jpeg' is not a depth codec" $<TARGET_FILE:hrr-probe> request --connect 127.0.0.1:1 --depth jpeg)
  set_tests_properties(cli.probe_rejects_an_unknown_codec PROPERTIES LABELS cli)
endif()

# The demo's judgement of where two walls meet (tools/demo/seams.py), on pictures the test draws.
hrr_judged_test(cli.seams_judge_dark_rows_and_steps_where_walls_meet 0 "seams: ok" ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/seams_check.py)
set_tests_properties(cli.seams_judge_dark_rows_and_steps_where_walls_meet PROPERTIES LABELS cli)

# bench/RESULTS.md's tables are what the JSON committed beside them gives (bench/reports.py).
hrr_judged_test(docs.bench_results_are_what_their_committed_json_gives 0 "results: every one of the [0-9]+ sections"
                ${HRR_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/bench/reports.py check)
set_tests_properties(docs.bench_results_are_what_their_committed_json_gives PROPERTIES LABELS cli TIMEOUT 120)

# Real MPI ranks: mpirun --oversubscribe, as root in CI and sessions. Open MPI's plugins are dlopen()ed
# and closed again, so what they keep until exit shows as leaks from "<unknown module>", which no
# suppression can name: leak checking is off for these tests, the rest of ASan and UBSan stays on.
# Each runs alone: several ranks on 2 cores, and some tests are about a node that falls behind.
# hrr_mpi_gtest(test-name ranks source LIBS libraries...)
function(hrr_mpi_gtest name ranks source)
  cmake_parse_arguments(MPI_TEST "" "" "LIBS" ${ARGN})
  get_filename_component(target ${source} NAME_WE)
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE ${MPI_TEST_LIBS} GTest::gtest hrr_warnings)
  add_test(NAME ${name} COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${ranks} $<TARGET_FILE:${target}>)
  set_tests_properties(${name} PROPERTIES LABELS mpi TIMEOUT 180 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endfunction()

if(TARGET hrr_sort_last)
  hrr_mpi_gtest(mpi.sort_last_over_3_ranks 3 mpi/test_sort_last.cpp LIBS hrr_sort_last)
endif()

if(TARGET hrr_displaynode_core)
  hrr_unit_test(test_frame_store unit/displaynode/test_frame_store.cpp LIBS hrr_displaynode_core)
  hrr_unit_test(test_node_agent unit/displaynode/test_node_agent.cpp LIBS hrr_displaynode_core)
  hrr_unit_test(test_cut_away unit/displaynode/test_cut_away.cpp LIBS hrr_displaynode_core)
  hrr_unit_test(test_frame_agreement unit/displaynode/test_frame_agreement.cpp LIBS hrr_displaynode_core)
  hrr_unit_test(test_screen_output unit/displaynode/test_screen_output.cpp LIBS hrr_displaynode_core)
  hrr_unit_test(test_reprojection unit/displaynode/test_reprojection.cpp LIBS hrr_displaynode_core)
  hrr_unit_test(test_hole_fill unit/displaynode/test_hole_fill.cpp LIBS hrr_displaynode_core)
  hrr_unit_test(test_local_layer unit/displaynode/test_local_layer.cpp LIBS hrr_displaynode_core)
  hrr_unit_test(test_menu_drawing unit/displaynode/test_menu_drawing.cpp LIBS hrr_displaynode_core)
endif()

# The display nodes' swap barrier over MPI: 4 ranks, the gateway's (rank 0) not in it.
if(TARGET hrr_displaynode_mpi)
  hrr_mpi_gtest(mpi.swap_barrier_over_4_ranks 4 mpi/test_swap_barrier.cpp LIBS hrr_displaynode_mpi)
endif()

# The gateway's fan-out: the gateway and the tests' 4-screen CAVE, 5 real ranks.
if(TARGET hrr_gateway_mpi AND TARGET hrr_displaynode_mpi)
  hrr_mpi_gtest(mpi.fanout_over_5_ranks 5 mpi/test_fanout.cpp LIBS hrr_gateway_mpi hrr_displaynode_mpi hrr_test_support)
endif()

# The gateway daemon in its MPI job (CONFIG.md §1) against the render server, stopped by SIGTERM:
# gateway_job.py in one of its modes (see its docstring), with NODE as ranks 1 and 2.
if(TARGET hrr-gateway AND TARGET hrr_displaynode_mpi AND TARGET hrr-render-server)
  add_executable(recording_node mpi/recording_node.cpp)
  target_link_libraries(recording_node PRIVATE hrr_displaynode_mpi hrr_warnings)
  # hrr_gateway_job(test-name node-target mode [labels])
  function(hrr_gateway_job name node mode)
    set(labels mpi ${ARGN})
    hrr_judged_test(${name} 0 "mpirun exited 0" ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/gateway_job.py ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:hrr-gateway>
                     $<TARGET_FILE:hrr-render-server> $<TARGET_FILE:${node}> ${mode})
    set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT 120 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endfunction()
  hrr_gateway_job(mpi.gateway_job_stops_cleanly_on_sigterm recording_node sway)
  # A CPU-use figure: judged on the release build only (under a sanitizer it would measure the sanitizer).
  hrr_gateway_job(mpi.idle_gateway_job_costs_no_cpu recording_node idle cpu_use)
  hrr_gateway_job(mpi.gateway_job_follows_dtrack_over_udp recording_node dtrack)
  if(TARGET hrr-displaynode)
    hrr_gateway_job(mpi.display_nodes_swap_in_lockstep hrr-displaynode agents)
    hrr_gateway_job(mpi.display_nodes_reproject_adaptive hrr-displaynode agents:adaptive)
    hrr_gateway_job(mpi.display_nodes_reproject_mesh_holes_with_local_content hrr-displaynode agents:mesh-holes+local)
    # A CPU-use figure too (see above): release build only.
    hrr_gateway_job(mpi.display_nodes_do_not_redraw_what_did_not_change hrr-displaynode agents-still:adaptive cpu_use)
    if(TARGET hrr_displaynode_gl)
      # display.backend gl, headless (llvmpipe here), the local layer composited on the GPU: the same screens as the CPU's.
      hrr_gateway_job(mpi.display_nodes_reproject_on_the_gpu_as_on_the_cpu hrr-displaynode agents-still-gl:adaptive+local gl)
      # The head moving: each node uploads its frames to the GPU ahead, off its frame loop, and swaps in lockstep.
      # Its rate is judged (lockstep ticks at 30 Hz): on the release build only, as a CPU-use figure is.
      hrr_gateway_job(mpi.display_nodes_upload_frames_to_the_gpu_ahead hrr-displaynode agents-gl:adaptive gl cpu_use)
    endif()
  endif()
endif()

# The display cluster as an operator runs it: hrr-launch --local, the status endpoint with its token,
# /metrics through a real Prometheus parser, settings by POST and SIGHUP, the live page in headless
# Chromium (its screenshot: status-page.png in the build directory). Debian's python3, for its
# python3-prometheus-client and python3-websocket.
if(TARGET hrr-launch AND TARGET hrr-displaynode AND TARGET hrr-render-server)
  hrr_judged_test(ops.operator_drives_the_cluster_through_its_status_endpoint 0 "operations job: ok" ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/ops/operations_job.py $<TARGET_FILE:hrr-launch>
                   $<TARGET_FILE:hrr-render-server> ${PROJECT_BINARY_DIR}/status-page.png)
  set_tests_properties(ops.operator_drives_the_cluster_through_its_status_endpoint PROPERTIES LABELS "mpi;browser" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# The job as hrr-gateway.service runs it, as far as a machine without systemd reproduces the unit: as
# nobody, no new privileges, no capabilities, a private /tmp, umask 0077.
if(TARGET hrr-launch AND TARGET hrr-displaynode AND TARGET hrr-render-server)
  hrr_judged_test(ops.the_job_runs_in_the_units_sandbox 0 "sandboxed job: ran and stopped as the unit runs it"
                  ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/ops/sandboxed_job.py $<TARGET_FILE:hrr-launch> $<TARGET_FILE:hrr-render-server>)
  set_tests_properties(ops.the_job_runs_in_the_units_sandbox PROPERTIES LABELS "mpi;ops" TIMEOUT 300 RUN_SERIAL TRUE
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# ./run demo's main job as a test: the render server, hrr-launch --local and the 4-wall CAVE of
# config/demo-cave.json, for 6 s; every screen must have shown remote frames and left its snapshot.
if(TARGET hrr-launch AND TARGET hrr-displaynode AND TARGET hrr-render-server)
  hrr_judged_test(e2e.demo_runs_the_whole_system 0 "demo: snapshots" ${HRR_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tools/demo/run_demo.py $<TARGET_FILE_DIR:hrr-launch> ${PROJECT_BINARY_DIR}/demo-test-output 6)
  set_tests_properties(e2e.demo_runs_the_whole_system PROPERTIES LABELS "mpi;e2e" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  # The desktop example runs the same way (the single layout, one node at 1280x720).
  hrr_judged_test(e2e.desktop_example_config_runs 0 "demo: snapshots" ${HRR_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tools/demo/run_demo.py $<TARGET_FILE_DIR:hrr-launch> ${PROJECT_BINARY_DIR}/desktop-test-output 5
                   ${PROJECT_SOURCE_DIR}/config/desktop.json)
  set_tests_properties(e2e.desktop_example_config_runs PROPERTIES LABELS "mpi;e2e" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# Static pose end to end: each screen's presented image against the same screen rendered directly by
# the reference renderer — identical over a lossless chain, within a stated PSNR over the default one.
if(TARGET hrr-launch AND TARGET hrr-displaynode AND TARGET hrr-render-server)
  add_executable(render_reference e2e/render_reference.cpp)
  target_link_libraries(render_reference PRIVATE hrr_render_server hrr_views hrr_warnings)
  hrr_judged_test(e2e.static_pose_screens_match_the_reference_renderer 0 "static pose: every screen as the reference renders it" ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/static_pose_job.py $<TARGET_FILE:hrr-launch>
                   $<TARGET_FILE:hrr-render-server> $<TARGET_FILE:render_reference>)
  set_tests_properties(e2e.static_pose_screens_match_the_reference_renderer PROPERTIES LABELS "mpi;e2e" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  # A second of full joystick with the remote stalled: N as CONFIG.md §4a says, every screen as the
  # reference renders the flown scene, motion_to_photon_ms measured.
  hrr_judged_test(e2e.flying_with_the_remote_stalled_moves_every_screen 0 "navigation: every screen flown as CONFIG.md says, with the remote stalled"
                   ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/navigation_job.py $<TARGET_FILE:hrr-launch> $<TARGET_FILE:hrr-render-server>
                   $<TARGET_FILE:render_reference>)
  set_tests_properties(e2e.flying_with_the_remote_stalled_moves_every_screen PROPERTIES LABELS "mpi;e2e" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  # The wand's menu: opened by its button, drawn with its text, operated by the ray and the trigger.
  hrr_judged_test(e2e.the_wand_menu_is_operated_by_the_ray_and_the_trigger 0 "menu: opened, operated by the ray and the trigger, closed"
                   ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/menu_job.py $<TARGET_FILE:hrr-launch> $<TARGET_FILE:hrr-render-server>)
  set_tests_properties(e2e.the_wand_menu_is_operated_by_the_ray_and_the_trigger PROPERTIES LABELS "mpi;e2e" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# The soak, 60 s of it (bench/soak runs 10 minutes): link cuts every 30 s, a SIGHUP with a new layout
# every 45 s; no process may grow, no two nodes may show different frames at a swap.
if(TARGET hrr-launch AND TARGET hrr-displaynode AND TARGET hrr-render-server AND TARGET hrr-link-relay)
  hrr_judged_test(soak.a_minute_of_link_cuts_and_reloads 0 "soak: nothing grew, nothing shown wrong" ${HRR_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/bench/soak/run_soak.py $<TARGET_FILE_DIR:hrr-launch> ${PROJECT_BINARY_DIR}/soak --seconds 60)
  set_tests_properties(soak.a_minute_of_link_cuts_and_reloads PROPERTIES LABELS "mpi;e2e;soak" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# Overload from the site's side: a 10 kHz tracking flood, then 200 slow clients at the status endpoint.
if(TARGET hrr-launch AND TARGET hrr-displaynode AND TARGET hrr-render-server)
  hrr_judged_test(e2e.a_tracking_flood_and_200_slow_status_clients_are_survived 0 "overload: survived" ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/overload_job.py $<TARGET_FILE:hrr-launch> $<TARGET_FILE:hrr-render-server>)
  # Its RSS bound holds under ASan only with a small quarantine (ASan keeps freed memory, 256 MiB by default).
  set_tests_properties(e2e.a_tracking_flood_and_200_slow_status_clients_are_survived PROPERTIES LABELS "mpi;e2e" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:quarantine_size_mb=8")
endif()

# A display node SIGKILLed: Open MPI cannot go on without a rank, so the job must stop at once and
# cleanly, saying which rank died; started again on the same config, the render server serves it.
if(TARGET hrr-launch AND TARGET hrr-displaynode AND TARGET hrr-render-server)
  hrr_judged_test(e2e.a_killed_display_node_stops_the_job_cleanly 0 "a killed display node: the job reported it" ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/killed_node_job.py $<TARGET_FILE:hrr-launch> $<TARGET_FILE:hrr-render-server>)
  set_tests_properties(e2e.a_killed_display_node_stops_the_job_cleanly PROPERTIES LABELS "mpi;e2e" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# A cut link end to end: hrr-link-relay between the render server and the gateway cuts the link for
# 3 s; the nodes keep their rate on the last frame, then show new frames; the swap logs agree.
if(TARGET hrr-launch AND TARGET hrr-displaynode AND TARGET hrr-render-server AND TARGET hrr-link-relay)
  hrr_judged_test(e2e.a_cut_link_is_survived_at_the_local_rate 0 "link cut: survived" ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/link_cut_job.py $<TARGET_FILE:hrr-launch>
                   $<TARGET_FILE:hrr-render-server> $<TARGET_FILE:hrr-link-relay>)
  set_tests_properties(e2e.a_cut_link_is_survived_at_the_local_rate PROPERTIES LABELS "mpi;e2e" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  # A moving head at 30 Hz over a link that holds the remote to a few Hz, the server killed and
  # started again, one node stopped twice for 2.5 s: the others keep their rate, the swap logs agree.
  hrr_judged_test(e2e.a_moving_head_a_restarted_server_and_a_slow_node 0 "faults: survived" ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/faults_job.py $<TARGET_FILE:hrr-launch>
                   $<TARGET_FILE:hrr-render-server> $<TARGET_FILE:hrr-link-relay>)
  set_tests_properties(e2e.a_moving_head_a_restarted_server_and_a_slow_node PROPERTIES LABELS "mpi;e2e" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  # A node kept slower than the remote for 8 s: the screens still show new frames, the same on every node.
  # A pace (frames a second) is judged on the release build only, as the CPU-use figures are (label cpu_use):
  # under ASan the nodes and the remote run at a third of it, and the slow node slower still.
  hrr_judged_test(e2e.a_node_slower_than_the_remote_slows_the_frames_and_never_stops_them 0 "slow node: survived" ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/slow_node_job.py $<TARGET_FILE:hrr-launch> $<TARGET_FILE:hrr-render-server>)
  set_tests_properties(e2e.a_node_slower_than_the_remote_slows_the_frames_and_never_stops_them PROPERTIES LABELS "mpi;e2e;cpu_use" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  # A still head over the playing motorbike (most tiles UNCHANGED), one node stopped for 2.5 s so that its
  # queue drops frames: it gets the next frame whole, and every node shows new frames again.
  hrr_judged_test(e2e.a_node_that_lost_frames_of_unchanged_tiles_shows_new_ones 0 "unchanged tiles: survived" ${HRR_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/unchanged_tiles_job.py $<TARGET_FILE:hrr-launch>
                   $<TARGET_FILE:hrr-render-server> $<TARGET_FILE:hrr-link-relay>)
  set_tests_properties(e2e.a_node_that_lost_frames_of_unchanged_tiles_shows_new_ones PROPERTIES LABELS "mpi;e2e" TIMEOUT 300 RUN_SERIAL TRUE ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
