# @package _global_
# Table 3.2 regenerated: the workspace of all seven designs. `python -m pipeline experiment=table_3_2`
# (add hydra/launcher=joblib to run the jobs in parallel). The sweep report holds the whole table.
stages: [workspace]
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      rig: d0,h1,h2,w1,w2,c1,c2
