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

if(TARGET pingpose-render)
  pingpose_add_test(test_render_cli SOURCES test_render_cli.cpp
    LIBS pingpose_common pingpose_test_support)
  pingpose_runnable(render_bin pingpose-render)
  pingpose_runnable(estimate_bin_r pingpose-estimate)
  pingpose_runnable(calibrate_bin pingpose-calibrate-camera)
  target_compile_definitions(test_render_cli PRIVATE PINGPOSE_RENDER_BIN="${render_bin}"
    PINGPOSE_ESTIMATE_BIN="${estimate_bin_r}" PINGPOSE_CALIBRATE_BIN="${calibrate_bin}"
    PINGPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_render_cli pingpose-render pingpose-estimate pingpose-calibrate-camera)
endif()

if(TARGET pingpose_eval)
  pingpose_add_test(test_benchset
    SOURCES test_benchset.cpp
    LIBS pingpose_eval ${OpenCV_LIBS})
endif()
