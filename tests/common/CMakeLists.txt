pingpose_add_test(test_common
  SOURCES test_camera.cpp test_pattern.cpp test_transforms.cpp
  LIBS pingpose_common)
target_sources(test_common PRIVATE test_json.cpp)
target_sources(test_common PRIVATE test_yaml_reader.cpp)
target_sources(test_common PRIVATE test_host_port.cpp test_mean_std.cpp)
