%YAML:1.0
---
# Default rig camera (docs/frames.md): 640 x 480, 48 deg horizontal opening angle,
# fx = fy = 320 / tan(24 deg). OpenCV FileStorage layout, as cv::calibrateCamera users have.
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 718.7318, 0., 319.5, 0., 718.7318, 239.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
