# The experiment report (stages/report.py, always last) and the sweep report (pipeline/report/callback.py).
defaults:
  - report_schema
  - _self_

dir: reports           # reports/<run-name>/{index.html,report.md}; relative to the project root unless absolute
embed_figures: false   # true: figures inlined in index.html as base64 (a single file); false: copied beside it
metrics_max_rows: 400  # rows of each stage's flattened metrics table in the report
