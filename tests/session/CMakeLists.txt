# Session files: format, crash safety (real processes killed with SIGKILL), exports, and the
# MCAP conformance check with the official TypeScript reader.

# The recorder process of the kill test: writes like the agent's onboard log.
add_executable(session_crash_writer crash_writer.cpp)
target_link_libraries(session_crash_writer PRIVATE pingpose_session)

pingpose_add_test(test_session
  SOURCES test_format.cpp test_reader.cpp test_export.cpp test_kill.cpp test_fields.cpp
  LIBS pingpose_session pingpose_protocol pingpose_test_support)
add_dependencies(test_session session_crash_writer pingpose-export)
pingpose_runnable(crash_writer_bin session_crash_writer)
pingpose_runnable(export_bin pingpose-export)
target_compile_definitions(test_session PRIVATE
  PINGPOSE_CRASH_WRITER="${crash_writer_bin}"
  PINGPOSE_EXPORT_TOOL="${export_bin}"
  PINGPOSE_MCAP_CHECK_DIR="${PROJECT_SOURCE_DIR}/scripts/mcap-check")
if(TARGET pingpose-gs)
  add_dependencies(test_session pingpose-gs)
  target_compile_definitions(test_session PRIVATE PINGPOSE_GS="$<TARGET_FILE:pingpose-gs>")
endif()
if(TARGET pingpose-ctl)
  add_dependencies(test_session pingpose-ctl)
  pingpose_runnable(ctl_bin pingpose-ctl)
  target_compile_definitions(test_session PRIVATE PINGPOSE_CTL="${ctl_bin}")
endif()
