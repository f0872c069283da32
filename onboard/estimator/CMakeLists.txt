add_library(pingpose_estimator
  src/estimator.cpp
  src/estimator_config.cpp
  src/pose_filter.cpp
  src/state_estimator.cpp
)
target_include_directories(pingpose_estimator PUBLIC include)
target_link_libraries(pingpose_estimator PUBLIC pingpose_common pingpose_detector pingpose_pose)
