pingpose_add_test(test_detector
  SOURCES test_detector.cpp
  LIBS pingpose_detector pingpose_test_alloc opencv_core opencv_imgproc opencv_imgcodecs)

# Tests on rendered frames, once the renderer module is part of the build.
if(TARGET pingpose_render)
  target_sources(test_detector PRIVATE test_detector_render.cpp)
  target_link_libraries(test_detector PRIVATE pingpose_render)
endif()
if(TARGET pingpose_render)
  # Measurement program, not a test: speed, centre errors over poses, photographs.
  add_executable(detector_tool detector_tool.cpp)
  target_link_libraries(detector_tool PRIVATE pingpose_detector pingpose_render
    opencv_core opencv_imgcodecs)
endif()
