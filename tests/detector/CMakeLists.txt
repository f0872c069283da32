pingpose_add_test(test_detector
  SOURCES test_detector.cpp
  LIBS pingpose_detector pingpose_test_alloc opencv_core opencv_imgproc opencv_imgcodecs)

find_package(hwy 1.0 CONFIG REQUIRED)
# Each stage of the detector alone, through its private header (onboard/detector/src).
pingpose_add_test(test_detector_stages
  SOURCES test_stage_colour_table.cpp test_stage_scan.cpp test_stage_regions.cpp
          test_stage_edges_fit.cpp
  LIBS pingpose_detector opencv_core opencv_imgproc hwy::hwy)
target_include_directories(test_detector_stages PRIVATE ${PROJECT_SOURCE_DIR}/onboard/detector/src)

# Tests on rendered frames, once the renderer module is part of the build.
if(TARGET pingpose_render)
  target_sources(test_detector PRIVATE test_detector_render.cpp)
  target_link_libraries(test_detector PRIVATE pingpose_render)
  target_include_directories(test_detector PRIVATE ${PROJECT_SOURCE_DIR}/onboard/detector/src)
endif()
if(TARGET pingpose_render)
  # Measurement program, not a test: speed, centre errors over poses, photographs.
  add_executable(detector_tool detector_tool.cpp)
  target_link_libraries(detector_tool PRIVATE pingpose_detector pingpose_render
    opencv_core opencv_imgcodecs)
endif()
