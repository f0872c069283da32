%YAML:1.0
---
calibration_time: "Sat 12 Dec 2026 10:00:00 UTC"
image_width: 640
image_height: 480
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 7.1234567890123456e+02, 0., 3.1850000000000000e+02, 0.,
       7.1334567890123456e+02, 2.4150000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -1.2e-01, 8.0e-02, 1.0e-04, -2.0e-04, -1.0e-02 ]
avg_reprojection_error: 0.21
