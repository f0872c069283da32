add_library(pingpose_detector STATIC
  src/detector.cpp
)
target_include_directories(pingpose_detector PUBLIC include)
target_link_libraries(pingpose_detector PUBLIC pingpose_common Eigen3::Eigen)
