pingpose_add_test(test_detector
  SOURCES test_detector.cpp
  LIBS pingpose_detector opencv_core opencv_imgproc)
