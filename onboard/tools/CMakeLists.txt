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
