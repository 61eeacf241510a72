# IPAnema 2 (Fraunhofer IPA; Pott et al., "IPAnema: a family of cable-driven parallel robots for industrial
# applications", 2013), 8 cables, from CASPR (data/caspr/IPAnema_2/, BSD-3-Clause, Darwin Lau).
# Cable set IROS_CASPR_2016: the variant CASPR ships for its IROS 2016 paper's reference case (the CASPR paper's
# Table I workspace benchmark); the symmetric IPAnema 2 layout is rig.cable_set=original.
defaults:
  - caspr_schema
  - caspr
  - _self_

name: ipanema_2
file: data/caspr/IPAnema_2/IPAnema_2_cables.xml
cable_set: IROS_CASPR_2016
