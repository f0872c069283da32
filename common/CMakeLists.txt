add_library(pingpose_common
  src/camera.cpp
  src/flight_state.cpp
  src/flight_volume.cpp
  src/image.cpp
  src/image_cv.cpp
  src/json.cpp
  src/pattern.cpp
  src/range_check.cpp
  src/transforms.cpp
  src/yaml_io.cpp
  src/config_range.cpp
  src/host_port.cpp
)
target_include_directories(pingpose_common PUBLIC include)
target_link_libraries(pingpose_common PUBLIC Eigen3::Eigen yaml-cpp PRIVATE opencv_imgproc)
target_compile_definitions(pingpose_common PRIVATE PINGPOSE_RESOURCE_DIR="${PINGPOSE_RESOURCE_DIR}")
