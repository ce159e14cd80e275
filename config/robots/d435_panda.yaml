# A second robot: an Intel RealSense D435 (active stereo) and a Franka Emika Panda press.
description: Intel RealSense D435 RGB-D cameras, Franka Emika Panda press arm, 5 g parcel scale
camera:
  model: Intel RealSense D435 (active IR stereo), 848 x 480 depth mode
  width: 848
  height: 480
  # The datasheet's depth FOV is 87 x 58 deg; with square pixels at 848 x 480, 57 deg
  # vertical gives 87.6 deg horizontal.
  fov_horizontal: 87.0
  fov_vertical: 57.0
  # RMS error sigma(z) = z^2 * subpixel / (f * baseline) from "Intel RealSense D400 Series
  # Product Family Datasheet" (rev. 009, 2020, section 4.4): subpixel 0.08 px, baseline
  # 50 mm; f is the depth image's focal length (441 px here), so sigma is 4.5 mm at 1.1 m
  # (the Xtion: 2.1 mm plus a 3.5 mm disparity step). Z16 depth in 1 mm units; the
  # datasheet's ideal range is 0.3 to 3 m.
  depth_noise: {model: active_stereo, subpixel: 0.08, baseline: 0.050, depth_unit: 0.001, min_range: 0.3, max_range: 3.0, rgb_sigma: 1.5}
arm:
  model: Franka Emika Panda (pybullet_data), press plate on the flange instead of the hand
  urdf: franka_panda/panda.urdf
  flange_link: panda_link8
  plate_offset: 0.0        # m: the plate sits on the flange face (the hand is left in, hidden, fingers locked)
  # N m: the Panda's wrist joints (5-7) take 12 N m at most, against 87 N m at joints 1-4;
  # the press stops well below the wrist's rating.
  effort_limit: 5.0
  press_speed: 0.015       # m/s
  # N m, the simulated position motors (not the Panda's 87 N m rating: with that, PyBullet's
  # position control lets the arm sag out of its ready pose under gravity).
  motor_force: 300.0
  ik_rest: [0.0, 0.3, 0.0, -2.0, 0.0, 2.3, 0.785]
  ik_lower: [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]
  ik_upper: [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]
ramp:
  tilt_rate: 0.08          # rad/s
scale:
  model: parcel scale, 5 g steps
  resolution: 0.005        # kg
  range: 10.0              # kg
