# @package _global_
# The drone-landing experiment (issue 29, stage `landing`): `python -m pipeline experiment=drone_landing`.
# A drone hovers over D0's moving deck (the FFG-7 landing spot in SS6 from the BEM ship model, tracked by the rig
# under the configured controller), estimates the deck's attitude from its camera and lands by each policy.
# On the hardware twin: landing.plant=twin sensors=paper_hardware (or sensors=hardware), README "On the hardware twin".
defaults:
  - override /trajectory: perry_ss6_bem
stages: [landing]
landing:
  payload: rigid   # the drone as a rigid body on the deck (issue 30)
