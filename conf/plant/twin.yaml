# Every controller kind (compare: ideal's es_clf_qp and mpc, and clf_qp_paper, pd_tension_distribution) on the
# ideal plant AND on the identified hardware twin of the sensors group
# (sensors=paper_hardware: PID on the low-passed load cell, motor dead band and sag, cable compliance, pulley
# friction, radio latency; issue 26), fed what the rig measures (state_source) and commanding desired tensions at each
# rate of update_hz (the seed's 1 Hz and 10 Hz, and a 100 Hz upgrade). The actuator model (delay, lag, gain, largest
# rate) is identified from the twin's step responses first (metrics twin.actuator_model); every MPC also runs
# predicting through it (pipeline/control/lag_model.py; cases "... actuators"). On sensors=paper_hardware (measured,
# periodic): delay 0.042 s, lag 0.302 s, gain 0.312 over 2 s, largest rate 8.96 N/s at a 12 N step and linearity
# 1.02 — its rate scales with the step: no slew limit. The fitted lag moves the true tension at most
# g (τ_max − τ_min) / T = 29.4 N/s (twin.actuator_model.realised_rate_max_n_s). The MPC's tension_rate_max of
# 280 N/s (a limit on the COMMANDED tensions) is kept: it lets a command cross the whole range in 0.1 s, a third of
# the lag's time constant, 9.5× the fastest the true tension can follow (its effect alone was not measured).
# Run: python -m pipeline experiment=control_twin
defaults:
  - ideal
  - /controller@compare.clf_qp_paper: clf_qp_paper
  - /controller@compare.pd_tension_distribution: pd_tension_distribution
  - _self_

name: twin
kind: twin
update_hz: [1.0, 10.0, 100.0]
state_source: encoder       # elastic FK of the encoder counts (pipeline/sensing/fk_estimate.py); mocap: the motion
                            #   capture of plant.mocap (conf/plant/ideal.yaml); truth: the oracle
preview: true               # also each controller given the reference advanced by the identified delay + lag
