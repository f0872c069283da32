# Issue 14, 1b: gross-error rate of candidate pattern geometries (docs/pattern-build.md).
add_executable(pingpose-pattern-study pattern_study.cpp)
target_link_libraries(pingpose-pattern-study PRIVATE pingpose_pose pingpose_common)

add_executable(pingpose-estimate pingpose_estimate.cpp)
target_link_libraries(pingpose-estimate PRIVATE pingpose_estimator ${OpenCV_LIBS})

# Colour calibration from frames that show the pattern (docs/colour-calibration.md).
add_executable(pingpose-calibrate-colour calibrate_colour_main.cpp)
target_link_libraries(pingpose-calibrate-colour
  PRIVATE pingpose_colour_calib pingpose_agent_config ${OpenCV_LIBS})

if(TARGET pingpose_render)
  # Accuracy over the operating range on rendered frames (tests, benchmarks, the CLI below).
  add_library(pingpose_eval eval/src/accuracy.cpp eval/src/benchset.cpp)
  target_include_directories(pingpose_eval PUBLIC eval/include)
  target_link_libraries(pingpose_eval PUBLIC pingpose_estimator pingpose_render ${OpenCV_LIBS})

  add_executable(pingpose-accuracy accuracy_main.cpp)
  target_link_libraries(pingpose-accuracy PRIVATE pingpose_eval)

  # The benchmark set of ordinary images (docs/benchmarks.md, "Real photographs").
  add_executable(pingpose-benchset benchset_main.cpp)
  target_link_libraries(pingpose-benchset PRIVATE pingpose_eval pingpose_agent_config)

  add_executable(pingpose-sequence-demo sequence_demo.cpp)
  target_link_libraries(pingpose-sequence-demo PRIVATE pingpose_estimator pingpose_render ${OpenCV_LIBS})
endif()

# Camera calibration on OpenCV's calib3d and aruco (docs/calibration.md).
add_library(pingpose_calib calib/src/camera_calibration.cpp)
target_include_directories(pingpose_calib PUBLIC calib/include)
target_link_libraries(pingpose_calib PUBLIC pingpose_common ${OpenCV_LIBS} opencv_aruco)

add_executable(pingpose-calibrate-camera calibrate_camera_main.cpp)
target_link_libraries(pingpose-calibrate-camera PRIVATE pingpose_calib pingpose_camera)

if(TARGET pingpose_render)
  # Frames with truth for trying the estimator and the calibration without hardware
  # (docs/render-tool.md).
  add_executable(pingpose-render render_main.cpp)
  target_link_libraries(pingpose-render PRIVATE pingpose_calib pingpose_render)
endif()
