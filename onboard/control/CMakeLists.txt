add_library(pingpose_control STATIC
  src/pid.cpp
  src/position_controller.cpp
  src/flight_manager.cpp
  src/envelope.cpp
)
target_include_directories(pingpose_control PUBLIC include)
target_link_libraries(pingpose_control PUBLIC pingpose_common Eigen3::Eigen)
