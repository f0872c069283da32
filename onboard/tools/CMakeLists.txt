add_executable(pingpose-estimate pingpose_estimate.cpp)
target_link_libraries(pingpose-estimate PRIVATE pingpose_estimator ${OpenCV_LIBS})

if(TARGET pingpose_render)
  add_executable(pingpose-sequence-demo sequence_demo.cpp)
  target_link_libraries(pingpose-sequence-demo PRIVATE pingpose_estimator pingpose_render ${OpenCV_LIBS})
endif()
