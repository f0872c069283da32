pingpose_add_test(test_pose
  SOURCES test_polynomial.cpp test_p3p.cpp test_pose_solver.cpp test_distortion_jacobian.cpp
  LIBS pingpose_pose pingpose_common pingpose_test_alloc ${OpenCV_LIBS})
