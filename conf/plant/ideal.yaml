# The plants the control stage evaluates its controllers on (pipeline/control/plant_config.py, issue 27). ideal: the
# rigid-body loop (true state, the commanded tensions on the cables exactly, every period); each controller option
# composed under `compare` (defaults list: /controller@compare.<name>: <option>) runs on it; the run's own controller
# (controller group) keeps its figures and top-level metrics. The report compares them side by side (S, S/S*,
# per-DOF RMSE, TV, solve times; issue 31 §5: the paper's es_clf_qp beside the MPC).
defaults:
  - plant_schema
  - /controller@compare.es_clf_qp: es_clf_qp
  - /controller@compare.mpc: mpc
  - _self_

name: ideal
kind: ideal
update_hz: []               # interface rates of the twin (unused on the ideal plant: each controller runs at its own rate)
state_source: encoder       # twin only (and landing.plant=twin, which reads it and mocap below)
mocap:                      # twin, state_source=mocap (pipeline/control/mocap.py). The seed tracked five markers on the
                            #   platform with three cameras (§4.2.4, Fig. 4.14) and gives no rate, latency or noise:
  rate_hz: 100.0            # ASSUMED: a small three-camera system; also the twin's loop rate (frames on its ticks)
  latency_s: 0.01           # ASSUMED: one frame; a ten-camera Qualisys system measured 6-7 ms at 200 Hz, "a fraction
                            #   over one frame" (ETH Zurich, qualisys.com/news/real-time-latency-tests-...-eth-zurich)
  position_sigma_m: 2.0e-4  # ASSUMED: between a Vicon's static variability < 0.025 mm and its dynamic error < 2 mm
                            #   (Merriaux et al., Sensors 17(7):1591, 2017), for three cameras rather than many
  rotation_sigma_rad: 4.0e-3  # ASSUMED: position_sigma_m over the markers' ~5 cm radius on the 0.10 m platform
  velocity_frames: 5        # velocity = slope of the line fit to the last 5 frames (40 ms at 100 Hz)
  seed: 0                   # the mocap noise draws
preview: false              # twin only
loadcell_gains: [0.0]       # twin only: an MPC-with-actuators case per observer gain, its tension state corrected by
                            #   the load cells (0: open loop from its own commands)
step_amplitude_n: 4.0       # twin only: the actuator identification's small desired-tension step a (N) along null(J) at
                            #   home; the large one is 3 a (pipeline/control/step_plan.py). Checked with the config: every
                            #   desired tension of both within 2-30 N at home (D0: τ₀ 17.27 / 14.78 N, 3 × 4 N peaks at
                            #   28.81 N; at most 4.41 N) and a >= 3 σ of every load cell / n_i (0.654 N on both sensors
                            #   options: σ 0.21 N)
step_duration_s: 3.0        # twin only: record of each step response (s), >= the fit's 2 s (step_plan.FIT_S)
yardstick_file: data/paper/control.csv   # S = Σ (RMSE_j / s_j)² with Table 4.2's RMSEs (the bound's yardstick)
yardstick_trajectory: periodic  # its Table 4.2 row, for every trajectory (it does not follow trajectory=); recorded in
                                #   the control metrics (yardstick); both keys must equal bound.yardstick_* when the
                                #   bound stage runs (S/S* on one yardstick)
