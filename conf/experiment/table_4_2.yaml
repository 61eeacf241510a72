# @package _global_
# Table 4.2 side by side: each controller on both trajectories, drone landing unannounced and announced.
# `python -m pipeline experiment=table_4_2`
stages: [control]
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      trajectory: periodic,perry_ss6_paper
      controller: es_clf_qp,clf_qp_paper,pd_tension_distribution
      landing.announced: false,true
