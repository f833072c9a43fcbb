%YAML:1.0
---
calibration_time: "Sun 13 Dec 2026 10:00:00 UTC"
nr_of_frames: 25
image_width: 640
image_height: 480
board_width: 9
board_height: 6
square_size: 2.5e-02
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.0805000000000000e+03, 0., 3.2125000000000000e+02, 0.,
       1.0797500000000000e+03, 2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -5.0000000000000003e-02, 1.0000000000000000e-02,
       1.0000000000000000e-03, -2.0000000000000000e-03,
       2.9999999999999997e-04 ]
avg_reprojection_error: 2.1e-01
