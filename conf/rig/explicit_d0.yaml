# An explicit rig: every cable's anchor (world) and platform point (body frame) written out, as a lab would
# enter its measured robot. These are the numbers the cube family generates for D0 (conf/rig/d0.yaml), so
# `rig=explicit_d0` and `rig=d0` must give the same results; edit them to describe another robot.
defaults:
  - explicit_schema
  - _self_

name: explicit_d0
family: explicit
cables:
  anchors:              # a_i (m), world frame: origin at the centre of the ground face, z up
    - [0.225, 0.225, 0.45]
    - [-0.225, 0.225, 0.45]
    - [-0.225, -0.225, 0.45]
    - [0.225, -0.225, 0.45]
    - [0.225, 0.225, 0.0]
    - [-0.225, 0.225, 0.0]
    - [-0.225, -0.225, 0.0]
    - [0.225, -0.225, 0.0]
  attachments:          # b_i (m), body frame (origin at the CoM here)
    - [0.05, 0.05, -0.0125]
    - [-0.05, 0.05, -0.0125]
    - [-0.05, -0.05, -0.0125]
    - [0.05, -0.05, -0.0125]
    - [0.025, 0.05, 0.0125]
    - [-0.025, 0.05, 0.0125]
    - [-0.025, -0.05, 0.0125]
    - [0.025, -0.05, 0.0125]
  tension_min: null     # per-cable limits (N); rig.tension below applies to all cables
  tension_max: null
  groups:
    upper: [0, 1, 2, 3]
    lower: [4, 5, 6, 7]
platform:
  mass_model: fixed      # the mass and inertia below (parts: from rig.platform.{deck, hardware, parts}, see d0.yaml)
  mass: 0.858
  com: [0.0, 0.0, 0.0]
  inertia:              # about the CoM, body axes (kg m²): the 0.10 × 0.10 × 0.025 m cuboid
    - [0.000759687500, 0.0, 0.0]
    - [0.0, 0.000759687500, 0.0]
    - [0.0, 0.0, 0.00143]
  box: [0.10, 0.10, 0.025]   # platform hull: a box of these edge lengths centred at the body origin
  deck: null            # the parts model's deck, fittings and lumped parts (mass_model: parts; see d0.yaml): none here
  hardware: null
  parts: null
frame:
  bounds: [[-0.225, 0.225], [-0.225, 0.225], [0.0, 0.45]]
  floor_z: 0.0
home:
  position: [0.0, 0.0, 0.225]
  rpy_deg: [0.0, 0.0, 0.0]
gravity: 9.81           # m/s², g of the rig's weight and dynamics
cable:
  diameter: 0.001
  youngs_modulus_pa: 76.0e9
tension:
  min: 2.0
  max: 30.0
