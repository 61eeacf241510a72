# Any spatial single-link CASPR model (darwinlau/CASPR XML), read by pipeline/rig/caspr.py:
#   python -m pipeline rig=caspr rig.file=<path to a CASPR <robot>_cables.xml> rig.cable_set=<id>
# The bodies file is found beside it by CASPR's naming (<robot>_bodies.xml). Supported: one link_rigid with a
# SPATIAL_EULER_XYZ joint, cable_ideal cables (no pulleys/springs); anything else stops with one error line.
# The pose is that of CASPR's joint frame; q_initial is the home pose. Presets: ipanema_2,
# cable_robot_simulator, segesta, nist_robocrane, caroca (data/caspr/, BSD-3-Clause, Darwin Lau).
# null means "take it from the XML" (or, for frame/platform, "none"). Lengths m, forces N.
defaults:
  - caspr_schema
  - _self_

name: caspr
family: caspr
file: data/caspr/IPAnema_2/IPAnema_2_cables.xml  # an example; relative paths resolve against the project root
cable_set: null         # null: the file's default_cable_set
gravity: 9.81           # m/s², g of the rig's weight and dynamics
cable:                  # CASPR models carry no cable data; our choice (Dyneema/UHMWPE rope):
  diameter: 0.0015      # 1.5 mm; used by the cable-interference test (3.4)
  youngs_modulus_pa: 1.0e11  # order of the UHMWPE fibre modulus (~100 GPa); the control simulation treats cables as inextensible
tension:                # rig-wide limits; when not null they override every cable's force_min/force_max
  min: null
  max: null
frame:
  bounds: null          # [[x0, x1], [y0, y1], [z0, z1]]; null: the anchors' bounding box
  floor_z: 0.0          # the ground: every shipped model has its joint limit q_min z = 0 there (CASPR has no floor element)
platform:
  box: null             # [dx, dy, dz] edges of a box hull centred at the joint origin; null: none (CASPR has no platform geometry)
home:
  position: null        # [x, y, z] of the joint frame; null: q_initial[:3]
  rpy_deg: null         # [roll, pitch, yaw] (R = Rz Ry Rx), degrees; null: CASPR's q_initial[3:] converted
