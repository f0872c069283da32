if(TARGET pingpose_render)
  pingpose_add_test(test_estimate_cli
    SOURCES test_estimate_cli.cpp
    LIBS pingpose_render ${OpenCV_LIBS})
  pingpose_runnable(estimate_bin pingpose-estimate)
  target_compile_definitions(test_estimate_cli PRIVATE PINGPOSE_ESTIMATE_BIN="${estimate_bin}")
  add_dependencies(test_estimate_cli pingpose-estimate)
endif()

if(TARGET pingpose_render)
  pingpose_add_test(test_calibrate_camera
    SOURCES test_calibrate_camera.cpp
    LIBS pingpose_calib pingpose_render pingpose_test_support)
endif()
