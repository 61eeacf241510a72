# Load-cell calibration (seed §4.2.2): least squares (4.1)–(4.4) per sensor on Table 4.4.
defaults:
  - calibration_schema
  - _self_

data: data/loadcell_calibration.csv  # rows: sensor; columns: applied weight in g; values: raw counts
outlier_z: 3.5       # flag a point whose leave-one-out error exceeds this many robust SDs (1.4826·MAD)
gravity: 9.80665     # m/s², grams → newtons
