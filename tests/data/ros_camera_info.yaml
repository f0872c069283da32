image_width: 752
image_height: 480
camera_name: firefly
camera_matrix:
  rows: 3
  cols: 3
  data: [720.1, 0, 375.2, 0, 719.4, 241.7, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.28, 0.07, 0.0003, -0.0002, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [720.1, 0, 375.2, 0, 0, 719.4, 241.7, 0, 0, 0, 1, 0]
