defaults:
  - report_schema
  - _self_

dir: reports
