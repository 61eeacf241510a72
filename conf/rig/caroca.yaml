# CAROCA (CASPR ships no citation for this model), 8 cables, suspended (all anchors at z = 3.221 m), from CASPR
# (data/caspr/CAROCA/, BSD-3-Clause, Darwin Lau), cable set "original" (the file's default). Of the file's other
# sets, "with_rotating_pulleys" models pulleys (not supported by the importer) and "gazebo_sim" is a simulation
# layout (rig.cable_set=gazebo_sim; it needs its own rig.frame.bounds).
# Body: the file's one active <link_rigid>, "Large Platform (Gazebo sim)", 150 kg (inertia 6.5/20/22.5 kg m²), the
# body CASPR itself loads; the 30 kg "Small Platform" (CoM 0.0738 m below the joint) is commented out in the file
# by CASPR's authors, and the importer reads no comments. So wrench feasibility here is for a 150 kg platform;
# for the small one, uncomment it in a copy of the file and point rig.file there. The workspace report names the
# body (metrics.json `body`).
# frame.bounds is given because the anchors' bounding box is flat: x, y from the anchors, z from CASPR's joint
# limit q_min z = 0 up to the anchors.
defaults:
  - caspr_schema
  - caspr
  - _self_

name: caroca
file: data/caspr/CAROCA/CAROCA_cables.xml
cable_set: original
cable:
  diameter: 0.002       # our choice for its 1 kN force limits, not from the source
frame:
  bounds: [[-1.659, 1.659], [-3.159, 3.159], [0.0, 3.221]]
