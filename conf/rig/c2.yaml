# Design C2 of Table 3.2 (seed §3.2): D0 with platform.attach_offset = 0.0375 m (−/+50 %); everything else inherits d0.yaml.
defaults:
  - cube_schema
  - d0
  - _self_

name: c2
platform:
  attach_offset: 0.0375
