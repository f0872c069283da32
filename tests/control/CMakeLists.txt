pingpose_add_test(test_control
  SOURCES test_pid.cpp test_position_controller.cpp test_flight_manager.cpp test_envelope.cpp
  LIBS pingpose_control pingpose_sim)
