pingpose_add_test(test_sim
  SOURCES test_quadrotor.cpp test_wind.cpp
  LIBS pingpose_sim)
