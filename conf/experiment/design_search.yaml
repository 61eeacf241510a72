# @package _global_
# The design search of issue 17 (stage `design`, conf/design/default.yaml): `python -m pipeline experiment=design_search`
# (the movable-pulley variant: add design=pulley_travel).
stages: [design]
landing:
  payload: rigid   # the drone as a rigid body on the deck (issue 30); the default run keeps point_mass
workspace:
  drone_on_deck: true   # the 8 cases' and the held-out orientations' statics carry the landed drone (the workspace
                        # stage's gravity wrench, as landing.payload models it); the seven's paper reading does not
