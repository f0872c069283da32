if(TARGET pingpose_agent)
  pingpose_add_test(test_agent
    SOURCES test_config.cpp test_stats.cpp test_closed_loop.cpp test_link_e2e.cpp test_link_safety.cpp test_replay_restart.cpp test_envelope_flight.cpp test_sources.cpp test_onboard_log.cpp
    LIBS pingpose_scenarios)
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
