# NIST RoboCrane (Albus, Bostelman & Dagalakis, J. Robot. Syst. 1993), 6 cables, suspended (all anchors at
# z = 3 m; pairs of cables share an anchor), from CASPR (data/caspr/NIST_ROBOCRANE/, BSD-3-Clause, Darwin Lau),
# cable set "original" (the only one).
# frame.bounds is given because the anchors' bounding box is flat (zero height): x, y from the anchors, z from
# CASPR's joint limit q_min z = 0 up to the anchors.
defaults:
  - caspr_schema
  - caspr
  - _self_

name: nist_robocrane
file: data/caspr/NIST_ROBOCRANE/NIST_RoboCrane_cables.xml
cable_set: original
cable:
  diameter: 0.002       # our choice for its 1–5 kN force limits, not from the source
frame:
  bounds: [[-3.0, 3.0], [-1.7321, 3.4642], [0.0, 3.0]]
