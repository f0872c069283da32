# The ground station: GoogleTest for the Qt-free core, QtTest for the GUI.
if(NOT TARGET pingpose_gs_core)
  return()
endif()
pingpose_add_test(test_gs_core
  SOURCES test_store.cpp test_statistics.cpp test_gains.cpp test_reprojection.cpp
          test_session.cpp test_link_client.cpp test_recording.cpp test_replay.cpp
          test_sync.cpp test_visibility.cpp test_autopilot.cpp test_plot_model.cpp
          test_operator_state.cpp test_parameters.cpp test_scene.cpp
  LIBS pingpose_gs_core yaml-cpp pingpose_test_support)

# The core against the agent's configuration code: presets load with --config, and the
# envelope built from get_config is the agent's.
if(TARGET pingpose_agent)
  pingpose_add_test(test_gs_agent_config
    SOURCES test_agent_config.cpp
    LIBS pingpose_gs_core pingpose_agent)
endif()

# The widgets alone (QtTest, offscreen).
if(TARGET pingpose_gs_gui)
  find_package(Qt6 QUIET COMPONENTS Test)
  if(Qt6Test_FOUND)
    set(CMAKE_AUTOMOC ON)
    add_executable(test_gs_widgets test_widgets.cpp)
    target_link_libraries(test_gs_widgets PRIVATE pingpose_gs_gui Qt6::Test)
    add_test(NAME test_gs_widgets COMMAND test_gs_widgets)
    set_tests_properties(test_gs_widgets PROPERTIES TIMEOUT 60
      ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
    # The parameter manager and the gain editor's checks (no agent).
    add_executable(test_gs_params test_params_gui.cpp)
    target_link_libraries(test_gs_params PRIVATE pingpose_gs_gui Qt6::Test)
    add_test(NAME test_gs_params COMMAND test_gs_params)
    set_tests_properties(test_gs_params PROPERTIES TIMEOUT 60
      ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
    # Replay, export and recording in the window, on synthetic sessions (no agent).
    add_executable(test_gs_replay test_replay_gui.cpp)
    target_link_libraries(test_gs_replay PRIVATE pingpose_gs_gui Qt6::Test)
    add_test(NAME test_gs_replay COMMAND test_gs_replay)
    set_tests_properties(test_gs_replay PROPERTIES TIMEOUT 60
      ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
    # The plot workspace and the log browser (issue 16, sections 1 and 5), no agent.
    add_executable(test_gs_plots test_plots_gui.cpp)
    target_link_libraries(test_gs_plots PRIVATE pingpose_gs_gui Qt6::Test)
    add_test(NAME test_gs_plots COMMAND test_gs_plots)
    set_tests_properties(test_gs_plots PROPERTIES TIMEOUT 60
      ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
    # The window against a small agent link on loopback (test_agent.hpp): link diagnostics,
    # latched states and reset, two windows in sync, the visible region.
    add_executable(test_gs_link_gui test_link_gui.cpp)
    target_link_libraries(test_gs_link_gui PRIVATE pingpose_gs_gui Qt6::Test)
    add_test(NAME test_gs_link_gui COMMAND test_gs_link_gui)
    set_tests_properties(test_gs_link_gui PROPERTIES TIMEOUT 120
      ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
    # The layout at 1280 x 720 and 1920 x 1080 and the states an operator must not miss,
    # against the same agent link and a synthetic session.
    add_executable(test_gs_layout test_layout_gui.cpp)
    target_link_libraries(test_gs_layout PRIVATE pingpose_gs_gui pingpose_session Qt6::Test)
    add_test(NAME test_gs_layout COMMAND test_gs_layout)
    set_tests_properties(test_gs_layout PROPERTIES TIMEOUT 120
      ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
  endif()
endif()

# The GUI end to end (QtTest, offscreen): the real agent on the simulator, started by the
# test on a free port with a temporary key file.
if(TARGET pingpose_gs_gui AND TARGET pingpose-agent)
  find_package(Qt6 QUIET COMPONENTS Test)
  if(Qt6Test_FOUND)
    set(CMAKE_AUTOMOC ON)
    add_executable(test_gs_gui test_gui.cpp)
    target_link_libraries(test_gs_gui PRIVATE pingpose_gs_gui Qt6::Test)
    target_compile_definitions(test_gs_gui PRIVATE
      PINGPOSE_AGENT_BIN="$<TARGET_FILE:pingpose-agent>")
    add_dependencies(test_gs_gui pingpose-agent)
    add_test(NAME test_gs_gui COMMAND test_gs_gui)
    set_tests_properties(test_gs_gui PROPERTIES TIMEOUT 120
      ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
    # The same with the simulated PX4 behind MAVLink: the autopilot panel and its events.
    add_executable(test_gs_autopilot_gui test_autopilot_gui.cpp)
    target_link_libraries(test_gs_autopilot_gui PRIVATE pingpose_gs_gui Qt6::Test)
    target_compile_definitions(test_gs_autopilot_gui PRIVATE
      PINGPOSE_AGENT_BIN="$<TARGET_FILE:pingpose-agent>")
    add_dependencies(test_gs_autopilot_gui pingpose-agent)
    add_test(NAME test_gs_autopilot_gui COMMAND test_gs_autopilot_gui)
    set_tests_properties(test_gs_autopilot_gui PROPERTIES TIMEOUT 120
      ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
  endif()
endif()
