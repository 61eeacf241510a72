# Design W2 of Table 3.2 (seed §3.2): D0 with platform.width = 0.15 m (−/+50 %); everything else inherits d0.yaml.
defaults:
  - cube_schema
  - d0
  - _self_

name: w2
platform:
  width: 0.15
