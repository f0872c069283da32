if(TARGET pingpose_eval)
  pingpose_add_test(test_estimator
    SOURCES test_estimator.cpp
    LIBS pingpose_eval)
endif()
if(TARGET pingpose_render)
  pingpose_add_test(test_estimator_alloc
    SOURCES test_estimator_alloc.cpp
    LIBS pingpose_estimator pingpose_render pingpose_test_alloc)
endif()
pingpose_add_test(test_pose_filter SOURCES test_pose_filter.cpp test_state_estimator.cpp LIBS pingpose_estimator)
