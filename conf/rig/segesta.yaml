# SEGESTA (Universität Duisburg-Essen; Reichert & Bruckmann, IFToMM 2015), 10 cables, from CASPR
# (data/caspr/SEGESTA/, BSD-3-Clause, Darwin Lau), cable set "original" (the only one).
defaults:
  - caspr_schema
  - caspr
  - _self_

name: segesta
file: data/caspr/SEGESTA/SEGESTA_cables.xml
cable_set: original
cable:
  diameter: 0.001       # our choice for a 1.5 m desktop rig, not from the source
