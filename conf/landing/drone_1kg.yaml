# The drone landing of seed §4.1.1: a 1 kg drone lands on the platform at t = 5 s (a point mass at the CoM).
# Default: the controller's model is NOT told (a real landing); landing.announced=true gives the paper's case,
# whose model carried the drone's mass.
defaults:
  - landing_schema
  - _self_

name: drone_1kg
mass_kg: 1.0
time_s: 5.0
announced: false
