# Feasible-workspace map (seed Ch. 3, Fig. 3.7 algorithm, Table 3.2). Lengths in m, angles in degrees.
defaults:
  - workspace_schema
  - _self_

grid_step_m: 0.01        # seed §3.2.1: "a resolution of 1 cm for translation in the x, y, and z axes"
grid: cells              # cell centres of the frame volume (Table 3.2 is a volume %); `nodes` adds the faces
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
