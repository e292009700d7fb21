%YAML:1.0
# KITTI odometry sequences 04-12, gray cameras (image_0/image_1), rectified.
# Standard values as shipped with ORB-SLAM2/3 (KITTI calib.txt P0/P1).
# The colour cameras (image_2/image_3) have a slightly different baseline;
# calib.txt of the sequence is read when no settings file is given.
Camera.type: "PinHole"

Camera.fx: 707.0912
Camera.fy: 707.0912
Camera.cx: 601.8873
Camera.cy: 183.1104

Camera.k1: 0.0
Camera.k2: 0.0
Camera.p1: 0.0
Camera.p2: 0.0

Camera.width: 1226
Camera.height: 370

Camera.fps: 10.0
# stereo baseline times fx (baseline = bf / fx metres)
Camera.bf: 379.8145
Camera.RGB: 1
