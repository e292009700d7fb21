%YAML:1.0
# EuRoC MAV dataset, VI-Sensor stereo pair (cam0 = left, cam1 = right), 752x480 gray.
# Unrectified: both cameras' pinhole intrinsics with radial-tangential distortion
# (from cam0/cam1 sensor.yaml) and the right camera's pose in the left camera,
# Stereo.T_c1_c2 = inv(T_BS_cam0) * T_BS_cam1. The rectified rig is computed on load.
File.version: "1.0"
Camera.type: "PinHole"

Camera1.fx: 458.654
Camera1.fy: 457.296
Camera1.cx: 367.215
Camera1.cy: 248.375
Camera1.k1: -0.28340811
Camera1.k2: 0.07395907
Camera1.p1: 0.00019359
Camera1.p2: 1.76187114e-05

Camera2.fx: 457.587
Camera2.fy: 456.134
Camera2.cx: 379.999
Camera2.cy: 255.238
Camera2.k1: -0.28368365
Camera2.k2: 0.07451284
Camera2.p1: -0.00010473
Camera2.p2: -3.55590700e-05

Camera.width: 752
Camera.height: 480
Camera.fps: 20
Camera.RGB: 1

Stereo.ThDepth: 60.0
Stereo.T_c1_c2: !!opencv-matrix
  rows: 4
  cols: 4
  dt: d
  data: [0.999997256477450, -0.002317135723285, -0.000343393120589, 0.110074137800440,
         0.002312067192420, 0.999898048506528, -0.014090668452670, -0.000156612054393,
         0.000376008102351, 0.014089835846697, 0.999900662638179, 0.000889382785436,
         0.0, 0.0, 0.0, 1.0]
