# The drone landing of seed §4.1.1: a 1 kg drone lands on the platform at t = 5 s.
# Default: the controller's model is NOT told (a real landing); landing.announced=true gives the paper's case,
# whose model carried the drone's mass.
defaults:
  - landing_schema
  - _self_

name: drone_1kg
mass_kg: 1.0
time_s: 5.0
announced: false
payload: point_mass     # the paper's reading (the default run): the mass added at the platform's CoM, no inertia.
                        # rigid: the drone below on the deck (pipeline/rig/parts.py loaded), the design search's model
drone:                  # the seed gives only the mass; the rest is ASSUMED for a 1 kg quadrotor (issue 30's numbers)
  inertia_kgm2: [[0.010, 0.0, 0.0], [0.0, 0.010, 0.0], [0.0, 0.0, 0.018]]
  com_height_m: 0.04    # CoM 4 cm above its feet
  feet_m: [[0.06, 0.06], [-0.06, 0.06], [-0.06, -0.06], [0.06, -0.06]]  # ASSUMED 0.12 m square landing gear
  deck_margin_m: 0.01   # a builder's margin around the feet on each side: deck >= 0.12 + 2 x 0.01 = 0.14 m
# --- the drone-landing experiment (stage landing, pipeline/landing/, issue 29; experiment=drone_landing). The
# control stage reads these keys with the group but uses none of them.
policies: [immediate, threshold, predictive, oracle]
landings: 50            # landings per policy, one per sea: sea seeds seed .. seed + 49 (trajectory.seed replaced)
seed: 0
plant: ideal            # the rig's plant: the rigid-body model the controller was designed on; twin: the sensors
                        #   group's hardware twin (sensors=paper_hardware: the identified one), the controller fed
                        #   plant.state_source (encoder | mocap | truth), the drone's impact and body on the twin
twin_update_hz: 10.0    # plant twin: desired tensions sent at the seed's faster tested rate (§4.2.4: 1 and 10 Hz)
estimator: paper        # the seed's Chapter 5 estimator (camera.fallback below camera.small_tilt_deg), as the camera stage
pnp: sqpnp              # the PnP alternative run on the same frames, its error measured beside (metrics estimation.*)
after_s: 1.0            # simulated after touchdown: peak tension, QP failures, platform error with the drone on deck
processes: 2            # Monte-Carlo worker processes (one sea each at a time)
hover:
  start_s: 6.0          # the drone arrives above the pad 1 s after the ship motion's 5 s fade-in
  max_wait_s: 20.0      # then waits at most this long for a descent to start (else a failed landing: timeout)
  altitude_m: 0.3       # camera 0.3 m above the deck: the 8 cm marker circle spans ~1/3 of the 31.1° image height
  noise_m: 0.003        # ASSUMED position-hold error std per axis (an indoor drone on motion capture: mm level)
  noise_time_s: 1.0     # ASSUMED correlation time of that error
  known_position_std_m: 0.0005   # ASSUMED: the drone's own estimate of that error (motion capture, sub-mm) and of
  known_velocity_std_m_s: 0.002  #   its rate (filtered, ~2/3 of the 3 mm/s rate std); predictive conditions on them
markers:                # the camera group's pattern shrunk onto D0's 0.10 m deck (the seed's 1 m at 5 m, 1/10 at 0.5 m)
  circle_diameter_m: 0.08
  marker_diameter_m: 0.008
descent:                # height of the feet above the deck centre (the altimeter's): cubic from hover to the flare
  time_s: 1.0           #   height in time_s, then down at touchdown_speed_m_s until the feet meet the deck
  flare_m: 0.01         # above the deck's tilt under a corner foot at the limits: 0.06 m (tan 5° + tan 3°) = 8.4 mm
  touchdown_speed_m_s: 0.01    # ASSUMED: 1 m/s at full scale (x translation_scale 0.01), a firm helicopter touchdown
gear:                   # ASSUMED for a 1 kg quadrotor's skids: 2 mm static deflection, damping ratio ~0.3
  stiffness_n_m: 5000.0
  damping_n_s_m: 30.0
full_scale:             # touchdown limits at full scale; the stage scales them by trajectory.ship.rotation_scale
                        # (angles) and translation_scale (lengths and, time being unscaled in the seed, velocities)
  roll_deg: 5.0         # NATO STANAG 4154 helicopter-operation criteria (significant single amplitudes) as
  pitch_deg: 3.0        #   conf/ship/ffg7.yaml quotes them, applied here to the instant of touchdown (stricter)
  vz_m_s: 2.0           # 14 CFR 29.725(a): limit drop test from 8 in, sqrt(2 g 0.2032 m) = 2.0 m/s sink speed
  lateral_m: 1.0        # ASSUMED: a landing within 1 m of the spot (order of a frigate's harpoon grid radius)
forecast:
  model: auto           # ar | spectral | auto: the one with the smaller forecast error on the compare seas
  order: 80             # states: AR(80) at the camera's 10 Hz (8 s of lags); 40 spectral bands
  measurement_std_deg: 0.1   # camera estimate error the Kalman filter assumes (the stage reports the measured one)
  level: 0.95          # predictive descends when the predicted probability that the touchdown meets every limit
                        #   (the chance constraint over the forecast's sample paths) reaches this level
  samples: 200          # forecast sample paths per frame (common random numbers per sea: seeded by the sea)
  ar_min_frames: 100    # 10 s of history before the online AR fit
  compare_seas: 4
  spectral_seed: 1000   # a sea outside the landings' seeds: its component amplitudes (no phases) = the spectrum
  calibration_seed: 2000   # seas 2000..2007 (outside the landings): the forecast's path covariance scaled per angle
  calibration_seas: 8      #   and horizon to its RMS error there (0: uncalibrated)
output:
  mcap_frames: 20
  mcap_rate_hz: 20.0
