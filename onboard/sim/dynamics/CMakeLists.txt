add_library(pingpose_sim STATIC
  src/quadrotor.cpp
  src/wind.cpp
)
target_include_directories(pingpose_sim PUBLIC include)
target_link_libraries(pingpose_sim PUBLIC pingpose_common Eigen3::Eigen)
