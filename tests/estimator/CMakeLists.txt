if(TARGET pingpose_eval)
  pingpose_add_test(test_estimator
    SOURCES test_estimator.cpp
    LIBS pingpose_eval)
endif()
