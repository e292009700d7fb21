%YAML:1.0
# KITTI odometry sequences 03, gray cameras (image_0/image_1), rectified.
# Standard values as shipped with ORB-SLAM2/3 (KITTI calib.txt P0/P1).
# The colour cameras (image_2/image_3) have a slightly different baseline;
# calib.txt of the sequence is read when no settings file is given.
Camera.type: "PinHole"

Camera.fx: 721.5377
Camera.fy: 721.5377
Camera.cx: 609.5593
Camera.cy: 172.854

Camera.k1: 0.0
Camera.k2: 0.0
Camera.p1: 0.0
Camera.p2: 0.0

Camera.width: 1242
Camera.height: 375

Camera.fps: 10.0
# stereo baseline times fx (baseline = bf / fx metres)
Camera.bf: 387.5744
Camera.RGB: 1
