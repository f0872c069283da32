if(TARGET pingpose_render)
  pingpose_add_test(test_colour_calibration
    SOURCES test_colour_calibration.cpp
    LIBS pingpose_colour_calib pingpose_eval pingpose_render pingpose_test_support yaml-cpp
         ${OpenCV_LIBS})
  pingpose_runnable(calibrate_colour_bin pingpose-calibrate-colour)
  target_compile_definitions(test_colour_calibration
    PRIVATE PINGPOSE_CALIBRATE_COLOUR_BIN="${calibrate_colour_bin}")
  add_dependencies(test_colour_calibration pingpose-calibrate-colour)
endif()
