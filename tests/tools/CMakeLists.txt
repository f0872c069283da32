if(TARGET pingpose_render)
  pingpose_add_test(test_estimate_cli
    SOURCES test_estimate_cli.cpp
    LIBS pingpose_render ${OpenCV_LIBS})
  pingpose_runnable(estimate_bin pingpose-estimate)
  target_compile_definitions(test_estimate_cli PRIVATE PINGPOSE_ESTIMATE_BIN="${estimate_bin}")
  add_dependencies(test_estimate_cli pingpose-estimate)
endif()
if(TARGET pingpose_eval)
  pingpose_add_test(test_benchset
    SOURCES test_benchset.cpp
    LIBS pingpose_eval ${OpenCV_LIBS})
endif()
