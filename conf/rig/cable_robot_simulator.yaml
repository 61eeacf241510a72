# The CableRobot Simulator (MPI for Biological Cybernetics, Tübingen; Miermeister et al., IROS 2016), 8 cables,
# from CASPR (data/caspr/The_Cable_Robot_Simulator/, BSD-3-Clause, Darwin Lau), cable set "original" (the
# file's default; "normal" is the other set).
defaults:
  - caspr_schema
  - caspr
  - _self_

name: cable_robot_simulator
file: data/caspr/The_Cable_Robot_Simulator/The_Cable_Robot_Simulator_cables.xml
cable_set: original
cable:
  diameter: 0.006       # our choice: a rope for its 1–14 kN cable forces (XML force_min/force_max), not from the source
