pingpose_add_test(test_render
  SOURCES test_render.cpp
  LIBS pingpose_render ${OpenCV_LIBS})
pingpose_add_test(test_camera_effects
  SOURCES test_camera_effects.cpp
  LIBS pingpose_render ${OpenCV_LIBS})
