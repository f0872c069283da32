if(TARGET pingpose_agent)
  pingpose_add_test(test_agent
    SOURCES test_config.cpp test_stats.cpp test_closed_loop.cpp test_mavlink_vehicle.cpp test_link_e2e.cpp test_link_safety.cpp test_replay_restart.cpp test_envelope_flight.cpp test_sources.cpp test_onboard_log.cpp test_realtime.cpp
    LIBS pingpose_scenarios)
  # The link against the node-mavlink autopilot emulator (real time, both processes).
  # One at a time: each runs a real-time agent and the emulator, which keep wall-clock rules.
  pingpose_add_test(test_mavlink_emulator SOURCES test_mavlink_emulator.cpp LIBS pingpose_agent
    PROPERTIES RESOURCE_LOCK realtime_mavlink)
  target_compile_definitions(test_mavlink_emulator PRIVATE
    PINGPOSE_MAVLINK_CHECK_DIR="${PROJECT_SOURCE_DIR}/scripts/mavlink-check")
  # The emulator's own check of its PX4 and ArduPilot rules, with a node-mavlink client.
  add_test(NAME mavlink_emulator_selftest
    COMMAND bash -c "bash '${PROJECT_SOURCE_DIR}/scripts/mavlink-check/install.sh' && node '${PROJECT_SOURCE_DIR}/scripts/mavlink-check/emulator_selftest.mjs'")
  set_tests_properties(mavlink_emulator_selftest PROPERTIES TIMEOUT 180)
  pingpose_runnable(agent_bin pingpose-agent)
  target_compile_definitions(test_agent PRIVATE PINGPOSE_AGENT_BIN="${agent_bin}")
  add_dependencies(test_agent pingpose-agent)
  # The autopilot status and the vehicle's events on the link and in the onboard log.
  target_sources(test_agent PRIVATE test_autopilot_link.cpp)
  # The README's scripted flight: pingpose-ctl fly against the agent, both as processes.
  if(TARGET pingpose-ctl)
    target_sources(test_agent PRIVATE test_scripted_flight.cpp)
    if(PINGPOSE_SANITIZE)
      # As tests/control/test_envelope.cpp: <regex> trips GCC 12's maybe-uninitialized under ASan.
      set_source_files_properties(test_scripted_flight.cpp PROPERTIES COMPILE_OPTIONS
        -Wno-maybe-uninitialized)
    endif()
    pingpose_runnable(ctl_bin pingpose-ctl)
    target_compile_definitions(test_agent PRIVATE PINGPOSE_CTL_PATH="${ctl_bin}")
    add_dependencies(test_agent pingpose-ctl)
  endif()
endif()
