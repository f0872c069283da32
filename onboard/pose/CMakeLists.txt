add_library(pingpose_pose
  src/polynomial.cpp
  src/p3p.cpp
  src/pose_solver.cpp
)
target_include_directories(pingpose_pose PUBLIC include)
target_link_libraries(pingpose_pose PUBLIC pingpose_common Eigen3::Eigen)
