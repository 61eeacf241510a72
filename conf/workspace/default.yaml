# Feasible-workspace map (seed Ch. 3, Fig. 3.7 algorithm, Table 3.2). Lengths in m, angles in degrees.
defaults:
  - workspace_schema
  - _self_

bounds_m: null           # [[x0, x1], [y0, y1], [z0, z1]] of the grid (m); null: the rig's frame box
grid_step_m: 0.01        # seed §3.2.1: "a resolution of 1 cm for translation in the x, y, and z axes"
axis_steps_m: null       # [sx, sy, sz] per-axis spacing overriding grid_step_m (e.g. CASPR's z in {2, 3, 4})
grid: cells              # cell centres of the frame volume (Table 3.2 is a volume %); `nodes` adds the faces
max_poses: 5000000       # largest grid per case (memory/time guard)
refine: false            # true: evaluate every 2^refine_levels-th node, refine only cells whose feasibility changes
refine_levels: 2
euler: rpy               # rpy: cases are [roll, pitch, yaw] (R = Rz Ry Rx); xyz: CASPR's XYZ Euler (R = Rx Ry Rz)
# conditions whose AND is `feasible`: the seed's set (tau >= 0, no cable-cable, cable-platform, frame or mesh
# contact) plus the floor. Others: wrench_feasible (capacity margin >= 0 within the tension limits), wrench_closure
conditions: [static, cable_cable, cable_platform, frame, mesh, floor]
columns: [static, wrench_feasible, capacity_margin, wrench_closure, cable_cable, line_cable_cable, cable_platform, frame, mesh, floor]
floor: true              # the platform cannot go through the ground (the paper's rigs: the frame's ground face)
required_wrench: [0, 0, 0, 0, 0, 0]  # half-widths [Fx, Fy, Fz, Mx, My, Mz] (N, N m) of a box around gravity
drone_on_deck: false     # false: the platform alone (the seed's Table 3.1/3.2). true: the gravity wrench of the platform
                         # carrying the landing's drone (landing.mass_kg) as landing.payload models it: point_mass adds
                         # its mass at the CoM, rigid the drone on the deck: combined mass and CoM, m g [e_z; (R c) x e_z]
cases:                   # Table 3.1, [roll, pitch, yaw] deg
  - [0, 0, 0]
  - [0, 0, 2]
  - [0, 5, 0]
  - [0, 5, 2]
  - [30, 0, 0]
  - [30, 0, 2]
  - [30, 5, 0]
  - [30, 5, 2]
fcl_sample: 2000         # grid poses per case re-checked with python-fcl (the reference)
seed: 0
frame_member_m: 0.02     # square frame members along the 12 cube edges, outside the cube (0: none); not in the seed
meshes: []               # extra collision meshes, e.g. [{path: data/meshes/drone.stl, on_platform: true, offset_m: [0, 0, 0.0125]}]
trends_grid_step_m: 0.02 # coarse grid for the ±50 % design variants used by the trend check (0: off)
threads: 2
chunk: 16384
mcap_points_max: 20000
figure_points_max: 15000
