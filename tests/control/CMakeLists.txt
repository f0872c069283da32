pingpose_add_test(test_control
  SOURCES test_pid.cpp test_position_controller.cpp test_flight_manager.cpp test_envelope.cpp
  LIBS pingpose_control pingpose_sim)
if(PINGPOSE_SANITIZE)
  # GCC 12 warns maybe-uninitialized inside <regex>'s std::function under -fsanitize=address
  # (a false positive of the sanitizer build only); the Release tree keeps the warning.
  set_source_files_properties(test_envelope.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
