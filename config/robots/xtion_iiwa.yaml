# The twin's default robot: the paper's Asus Xtion Pro cameras and a KUKA LBR iiwa press.
# Its values are the paper's set-up (config/rocs.yaml keeps the same ones as defaults), so
# acquiring with this profile changes no number and no run id.
description: Asus Xtion Pro RGB-D cameras, KUKA LBR iiwa 7 press arm, 1 g kitchen scale
camera:
  model: Asus Xtion Pro (PrimeSense structured light)
  width: 640
  height: 480
  fov_horizontal: 58.0
  fov_vertical: 45.0
  # sigma(z) = a + b (z - z0)^2 (Nguyen, Izadi and Lovell 2012, eq. 2), then depth
  # quantised in 1/8-pixel steps of the disparity f * baseline / z.
  depth_noise: {model: structured_light, a: 0.0012, b: 0.0019, z0: 0.4, baseline: 0.075, subpixel: 8, min_range: 0.5, max_range: 3.5, rgb_sigma: 1.5}
arm:
  model: KUKA LBR iiwa 7 R800 (pybullet_data)
  urdf: kuka_iiwa/model.urdf
  flange_link: lbr_iiwa_link_7
  plate_offset: 0.071      # m, link-7 frame to the flange face
  effort_limit: 8.0        # N m, the paper's
  press_speed: 0.02        # m/s
  motor_force: 300.0       # N m
  ik_rest: [0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0]
  ik_lower: [-2.96, -2.09, -2.96, -2.09, -2.96, -2.09, -3.05]
  ik_upper: [2.96, 2.09, 2.96, 2.09, 2.96, 2.09, 3.05]
ramp:
  tilt_rate: 0.05          # rad/s, the paper's
scale:
  model: kitchen scale, whole grams
  resolution: 0.001        # kg
  range: 5.0               # kg
