pingpose_add_test(test_render
  SOURCES test_render.cpp
  LIBS pingpose_render ${OpenCV_LIBS})
