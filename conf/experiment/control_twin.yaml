# @package _global_
# Issue 27: every controller on the ideal plant and on the identified hardware twin at the seed's 1 Hz and 10 Hz and
# a 100 Hz interface, the controller fed the encoder FK state (plant.state_source=mocap: a motion capture); the 1 kg
# landing unannounced.
# python -m pipeline experiment=control_twin [trajectory=perry_ss6_paper] [plant.state_source=mocap]
defaults:
  - override /plant: twin
  - override /sensors: paper_hardware

stages: [control]
