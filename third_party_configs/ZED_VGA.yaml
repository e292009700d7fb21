%YAML:1.0
# TEMPLATE: Stereolabs ZED at VGA (672x376), unrectified raw images.
# These are PLAUSIBLE PLACEHOLDER values, not a real camera. Fill them from your
# camera's factory calibration SN<serial>.conf, sections [LEFT_CAM_VGA] and
# [RIGHT_CAM_VGA] (fx fy cx cy k1 k2 p1 p2 k3) and [STEREO] (Baseline in mm -> metres,
# TY/TZ in mm, rotation = Rodrigues(RX_VGA, CV_VGA, RZ_VGA)), or load the .conf file
# directly with dymslam::loadZedConf(path, ZedResolution).
File.version: "1.0"
Camera.type: "PinHole"

Camera1.fx: 350.0
Camera1.fy: 350.0
Camera1.cx: 336.5
Camera1.cy: 188.5
Camera1.k1: -0.1712
Camera1.k2: 0.0254
Camera1.p1: 0.0
Camera1.p2: 0.0
Camera1.k3: 0.0

Camera2.fx: 350.0
Camera2.fy: 350.0
Camera2.cx: 335.5
Camera2.cy: 187.0
Camera2.k1: -0.1705
Camera2.k2: 0.0249
Camera2.p1: 0.0
Camera2.p2: 0.0
Camera2.k3: 0.0

Camera.width: 672
Camera.height: 376
Camera.fps: 30
Camera.RGB: 1

# Right camera in left-camera coordinates (metres); ZED baseline ~0.12 m (ZED Mini 0.063 m).
Stereo.T_c1_c2: !!opencv-matrix
  rows: 4
  cols: 4
  dt: d
  data: [1.0, 0.0, 0.0, 0.12,
         0.0, 1.0, 0.0, 0.0,
         0.0, 0.0, 1.0, 0.0,
         0.0, 0.0, 0.0, 1.0]
