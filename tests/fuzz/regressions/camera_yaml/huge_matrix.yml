%YAML:1.0
---
image_width: 32
image_height: 18
camera_name: cam_01
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.9068057481507363e+01, 0., 1.5500000000000000e+01, 0.,
       1.9068057481507363e+01, 8.5000000000000000e+00, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows:ò 5
   cols: 1
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
rotation_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., -6.9614583607375013e-01,
       -7.1790039345105494e-01, 0., 7.1790039345105494e-01,
       -6.9614583607375013e-01 ]
translation_vector: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0., 3.6330110820098827e-01, 2.9292511508540766e+00 ]
