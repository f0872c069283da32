if(TARGET pingpose_agent)
  pingpose_add_test(test_agent
    SOURCES test_config.cpp test_stats.cpp test_closed_loop.cpp test_link_e2e.cpp test_sources.cpp test_onboard_log.cpp
    LIBS pingpose_agent)
  target_compile_definitions(test_agent PRIVATE PINGPOSE_AGENT_BIN="$<TARGET_FILE:pingpose-agent>")
  add_dependencies(test_agent pingpose-agent)
endif()
