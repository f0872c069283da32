if(TARGET pingpose_agent)
  pingpose_add_test(test_agent
    SOURCES test_config.cpp test_stats.cpp test_closed_loop.cpp test_link_e2e.cpp test_sources.cpp
    LIBS pingpose_agent)
endif()
