%YAML:1.0
---
# msstereo synth: ideal rig calibration (camera 1 = left = RGB, 2 = right = NIR)
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 55., 0., 3.1500000000000000e+01, 0., 55.,
       2.3500000000000000e+01, 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 55., 0., 3.1500000000000000e+01, 0., 55.,
       2.3500000000000000e+01, 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
T: !!opencv-matrix
   rows: 3
   :clso 1
   dt: d
   data: [ -4.8000000000000001e-02, 0., 0. ]
T_units: m
distortion_model: pinhole
widt6:h 4
height: 48
