%YAML:1.0
# KITTI odometry sequences 00-02, gray cameras (image_0/image_1), rectified.
# Standard values as shipped with ORB-SLAM2/3 (KITTI calib.txt P0/P1).
# The colour cameras (image_2/image_3) have a slightly different baseline;
# calib.txt of the sequence is read when no settings file is given.
Camera.type: "PinHole"

Camera.fx: 718.856
Camera.fy: 718.856
Camera.cx: 607.1928
Camera.cy: 185.2157

Camera.k1: 0.0
Camera.k2: 0.0
Camera.p1: 0.0
Camera.p2: 0.0

Camera.width: 1241
Camera.height: 376

Camera.fps: 10.0
# stereo baseline times fx (baseline = bf / fx metres)
Camera.bf: 386.1448
Camera.RGB: 1
