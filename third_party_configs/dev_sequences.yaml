%YAML:1.0
# The rendered development sequences (dev_corridor, dev_turntable): ZED VGA size,
# rectified, identical pinhole intrinsics, baseline 0.12 m (bf = 350 * 0.12 = 42).
Camera.type: "PinHole"

Camera.fx: 350.0
Camera.fy: 350.0
Camera.cx: 335.5
Camera.cy: 187.5

Camera.k1: 0.0
Camera.k2: 0.0
Camera.p1: 0.0
Camera.p2: 0.0

Camera.width: 672
Camera.height: 376

Camera.fps: 15.0
Camera.bf: 42.0
Camera.RGB: 1
