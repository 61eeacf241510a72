# Hardware twin of the seed's simulator (§4.2, Table 4.3, Fig. 4.8/4.12) and the tension fusion it proposes (§4.3,
# §8.1). SI units unless a key says otherwise. pipeline/sensing/twin.py describes the loop.
defaults:
  - sensors_schema
  - _self_

name: hardware
update_hz: 10.0          # desired-tension update rate (contract key; the seed tested 1 Hz and 10 Hz — both always run)
feedback: loadcell       # PID feedback (contract key): loadcell = the paper's low-passed load cell | fused = Kalman estimate
                         #   | oracle = the true tension (the ceiling any estimator can reach; always run at 10 Hz)
desired_source: model    # model: the CLF-QP of the `controller` group drives the rigid model along the trajectory and its
                         #   tension profile is sent to the hardware | twin: the CLF-QP is stepped on the twin's own
                         #   state at update_hz (closed loop; §8.1 real-time feedback)
feedforward: kinematic   # kinematic: each motor also gets the winch speed of the reference's IK cable-length rate as a
                         #   voltage feed-forward | none: PID on tension only, exactly Fig. 4.12a. With stiff cables a pure
                         #   tension loop hardly moves the platform (its pose lives in the soft directions of dτ/dL_u, ~50×
                         #   below the cable stiffness); the ablation runs show it.
motion_scale:            # the stage's reference motion about home scaled by these (rates alike): 1 = the trajectory
  translation: 1.0       #   group's motion (Table 4.1); sensors=paper_hardware fits the seed's hardware test's
  rotation: 1.0
loop_hz: 100.0           # Teensy PID loop, encoder read and filter rate (assumed)
sim_dt_s: 0.0005         # RK4 step of platform + cables + motors
seed: 0                  # sensor noise, drop-outs, homing and stiffness errors (the same draw in every run)
nis_seeds: [0, 1, 2]     # Kalman consistency on the twin: the 1 Hz and 10 Hz tests repeated with each of these seeds (a
                         #   seed equal to `seed` reuses that run); metrics `consistency`
ablation: true           # also run the regimes below, no feed-forward, the PID integral reset at each update, the
                         #   other noise unit (~13 runs more)

motor:                   # Pololu 37D 150:1 24 V gearmotor with 64 CPR encoder (#4687/4697), 37D datasheet rev 1.2
  stall_torque_nm: 4.81  # 49 kg·cm: the datasheet's 12 V 150:1 extrapolated stall; "the 24 V versions offer approximately
                         #   the same speed and torque at 24 V" (45 kg·cm = 4.4 N·m is also quoted for this motor; ±10 %)
  no_load_speed_rpm: 68.0  # datasheet, 24 V 150:1
  stall_current_a: 3.0   # datasheet, 24 V versions
  supply_voltage_v: 24.0
  gear_ratio: 150.0      # nominal
  encoder_cpr: 64.0      # counts per motor revolution (both edges, both channels): 64 × 150 = 9600 per output revolution
  rotor_inertia_kgm2: 1.5e-6  # not in the datasheet (assumed for a 34.5 mm can): J = 0.034 kg·m² at the output, τ_m = 50 ms
  roller_radius_m: 0.01  # winch roller (not in the seed; assumed): 0.071 m/s no-load cable speed, 6.5 µm per count
  deadband_v: 0.5        # PWM dead band of motor + DRV8874 (§4.3 "unreliable response to PWM signals"); assumed
  supply_resistance_ohm: 0.0  # source resistance of the shared supply (its sag under load); 0 = an ideal supply

cable:                   # Kevlar E and diameter come from the rig group (rig.cable.youngs_modulus_pa, rig.cable.diameter)
  series_compliance_m_per_n: 1.0e-4  # pulley mount, knots and the inline DYMH-103 load cell (assumed): k ≈ 9.4 kN/m in
                                     #   total against E·A/L ≈ 170 kN/m of the cable alone
  damping_n_s_per_m: 5.0   # axial loss (assumed)
  friction_n: 0.0          # Coulomb pulley friction on the moving cable (N); 0 = frictionless pulleys
  friction_coef: 0.0       # capstan-like pulley friction, share of the tension
  friction_speed_m_per_s: 0.001  # cable speed over which the friction's sign is smoothed (tanh; numerical, not physical)
  homing_error_m: 1.0e-4   # σ of each cable's length at encoder zero as the estimator believes it (homing, assumed)
  stiffness_error: 0.03    # σ of the estimator's relative stiffness error per cable (assumed)

loadcell:
  rate_hz: 10.0          # seed §4.2.2: sensor data at 10 Hz
  latency_s: 0.03        # NRF24L01 radio hop(s) Mega → Uno → Teensy (Fig. 4.8; assumed)
  noise_sigma: [0.0132, 0.0163, 0.0214, 0.0119, 0.0149, 0.0158, 0.0150, 0.0130]  # Fig. 4.11, sensors 1–8, unit not stated
  noise_unit: kgf        # kgf: σ in kg of the calibrated reading (0.13–0.21 N) | N: σ in newtons (1.3–2.2 g); kgf is the
                         #   conservative reading; the ablation runs the other one
  sensor_ids: [1, 2, 3, 4, 5, 6, 7, 8]  # calibration sensor id of cables 0..7 (cable order of pipeline/rig/geometry.py)
  fit: robust            # calibration line used: plain = Table 4.5 style LS on all points | robust = without flagged outliers
  lowpass_hz: 2.0        # the paper's low-pass on tension data (Fig. 4.12b; cutoff not given, assumed)

pid:
  mode: simc             # simc: gains from the loop delay (Skogestad's SIMC rule, pid.py) — the delay depends on the
                         #   feedback, so each feedback gets the gains it can afford | fixed: kp, ki, kd below
  tau_c_factor: 1.0      # SIMC closed-loop time constant τ_c = factor × delay (1 = "tight": settles within ~1 s on the
                         #   load cell, as the seed says its PID did at 1 Hz)
  kp: 0.15               # fixed mode: V/N
  ki: 0.3                # fixed mode: V/(N·s)
  kd: 0.0                # fixed mode: V·s/N
  derivative_time_factor: 0.0  # simc mode: derivative time T_d = factor × delay, K_d = K_p T_d (on the error, Fig.
                         #   4.12a: each setpoint step kicks it); 0 = the PI of the SIMC rule
  derivative_filter_s: 0.05
  limit_v: 24.0
  reset_on_update: false # true: integral restarted at every desired-tension update (a hypothesis about the seed's firmware)

fusion:
  filter: per_cable      # per_cable: eight filters [τ_s, τ̇_s, b, d, delayed τ] | joint: one 24-state filter with the bias
                         #   shape of the FK (kalman.py)
  process_voltage_v: 0.15  # command change the motor model turns into the floor σ_a of the white tension acceleration
                           #   (kalman.motor_accel_std; 0.15 V: σ_a ≈ 83 N/s²); the commands' own acceleration is added
                           #   per tick (command_accel_share). Chosen with the three keys below on the twin's tuning
                           #   seeds 10/11 (never the reported 0/1/2) for the consistency tests: README "Kalman consistency"
  offset_walk_n_per_sqrt_s: 0.1  # random walk of the encoder-tension bias b (the slow FK error: wrench, stiffness)
  encoder_model_std_n: 0.01      # unmodelled encoder-tension error added to the quantisation noise
  dynamic_tension_std_n: 0.1     # per-cable filter: σ_d of the share d of the true tension the encoder's quasi-static
                                 #   FK misses (the platform's vibration on its cables, 18 Hz), a first-order
                                 #   Gauss–Markov state (kalman.py); measured on the twin: 0.1–0.25 N
  dynamic_tension_time_s: 0.1    # its correlation time T_d (measured: 0.1–0.3 s)
  command_accel_share: 1.0       # β: the share of the motor acceleration of the commands the rig sent
                                 #   (kalman.CommandAccel) added to σ_a each tick, both filters; 0 = σ_a alone
  complementary_hz: 0.3  # crossover of the complementary filter

dropouts:                # radio faults on the load-cell packets; the filters coast, the gaps are counted
  packet_loss: 0.02
  nan_prob: 0.01         # per value of an arriving packet
  encoder_loss: 0.0      # per tick
  outage_start_s: 6.0    # every packet sampled in [start, start + outage) is lost
  outage_s: 0.5

# Loop regimes run beside the configured one when `ablation` is on: each runs the seed's two tests (1 Hz, 10 Hz, PID on
# the load cell) and 10 Hz with fused and with true-tension (oracle) feedback. They show where the seed's "10 Hz tracks
# worse than 1 Hz" appears (metrics `mechanism`, figure fusion_mechanism).
regimes:
  - name: closed_loop            # the CLF-QP (100 Hz gains) stepped on the twin's state at 1 or 10 Hz, a PID slower than the
    desired_source: twin         #   update (factor 4: settles in ~3 s); its desired tensions swing between the limits
    tau_c_factor: 4.0
  - name: pid_past_margin        # the open-loop profile with a PID tuned tighter than its delay allows (factor 0.5)
    desired_source: model
    tau_c_factor: 0.5

hardware_seeds: [0, 1, 2]  # noise seeds of the seed's two tests run on the plant alone (pipeline/sensing/hardware.py);
                         #   metrics `hardware.hz1.*`, `hardware.hz10.*` are their means
uncertain: []            # parameters the identification fits (stage identify); see sensors=paper_hardware
identify:                # budget of the identification (stage identify, `experiment=twin_identification`)
  n_trials: 240          # parameter vectors evaluated (Optuna TPE)
  batch: 8               # trials asked, then evaluated in one batched twin call (progress logged per batch)
  startup_trials: 24     # random trials before TPE
  seeds: [0, 1, 2]       # each trial is the mean over these noise seeds (>= 3)
  sampler_seed: 0
  sensitivity_step: 0.1  # ±10 % steps (of the range's log width) for the sensitivities at the fit
