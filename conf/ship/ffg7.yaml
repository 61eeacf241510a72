# USS Oliver Hazard Perry-class frigate (FFG-7, short hull) for the BEM seakeeping model (pipeline/ship/, stage
# `hydro`, issue 28). Sources of each number are on its line; "assumed" marks what no source we had gives.
defaults:
  - ship_schema
  - /trajectory@closed_form: perry_ss6   # the closed-form box-hull model (pipeline/motion/rao.py) the BEM is shown
                                         #   beside: its vessel, RAO modes and sea, at speed_mps (below)
  - _self_

name: ffg7
rho_kg_m3: 1025.0       # sea water
g_m_s2: 9.80665         # standard gravity (the value of pipeline.motion.rao)
hull:
  length_m: 124.4       # waterline length, 408 ft (Jane's Fighting Ships, FFG-7 class entry; the value the seed's
                        #   ship model uses, conf/trajectory/perry_ss6.yaml). Overall length is 135.6 m (445 ft)
  beam_m: 13.7          # 45 ft (Jane's Fighting Ships)
  draft_m: 4.5          # hull draft, 14.8 ft: ASSUMED from the 22 ft (6.7 m) navigational draft, which includes the
                        #   SQS-56 sonar dome below the keel (as in perry_ss6.yaml)
  depth_m: 9.1          # keel to the main deck amidships: ASSUMED (freeboard 4.6 m, from the class's profile drawings)
  displacement_t: 4166  # full load, 4,100 long tons (Jane's Fighting Ships; Wikipedia "Oliver Hazard Perry-class
                        #   frigate" quotes the same) × 1.01605 t per long ton = 4166 t
  cb: 0.53              # block coefficient: DERIVED, Δ/(ρ L B T) = 4166e3/(1025·124.4·13.7·4.5) = 0.530, not published
  cm: 0.78              # midship coefficient: ASSUMED, typical of frigates (0.75–0.82; Schneekluth & Bertram 1998,
                        #   Ship Design for Efficiency and Economy, ch. 2)
  kg_m: 4.7             # CoG above the keel: ASSUMED (no published value). This form's KM is 5.7 m (KB 2.7 + BM 3.0,
                        #   from the mesh), so GM_T ≈ 1.0 m, a frigate's usual value (metric hydro.hydrostatics.gm_m).
                        #   The real ship has a higher KG and KM (a fuller, flared waterplane than this separable form)
  gyration:             # radii of gyration about the CoG, ASSUMED typical ship values (Journée & Massie 2001,
    roll_beam: 0.40     #   Offshore Hydromechanics, §6; Lloyd 1989, Seakeeping): k_xx = 0.40 B,
    pitch_length: 0.25  #   k_yy = 0.25 L,
    yaw_length: 0.25    #   k_zz = 0.25 L
  roll_damping_ratio: 0.10  # ζ_v, viscous roll damping (friction, eddy making, bilge keels, lift at speed) as a share
                        #   of critical, added to the BEM's wave-radiation part (≈ 0.001 here). ASSUMED, not computed for
                        #   this hull: of the order reported for frigates with bilge keels at 10–20° roll amplitudes
                        #   (Himeno 1981, "Prediction of ship roll damping — state of the art", Univ. Michigan NA report
                        #   239, reviews Ikeda's components). With 0.05 the deck roll SSA in SS6 (10 kn, 60°) is
                        #   27.8° against 18.8° (× 1.48), operability 10.4 % against 13.2 % (README, ship
                        #   hydrodynamics: the command, on a 91-point ω grid, which ζ 0.05 needs)
station_keeping:        # speed control and autopilot as soft springs on surge, sway, yaw (pipeline/ship/response.py):
  period_s: 30.0        #   ASSUMED natural period (s): typical of a frigate's heading autopilot loop; responses at
  damping_ratio: 1.0    #   encounter periods well below it are the free hull's; critically damped (ASSUMED)
mesh:
  panels_length: 30     # panels along half the waterline length (per quarter hull; cosine-clustered to the stem)
  panels_girth: 8       # panels from the waterline to the keel, per side
  panels_lid: 4         # lid panels across the half beam (irregular-frequency removal)
  displacement_tol: 0.02  # |ρ∇_mesh / displacement − 1| allowed (issue 28: within 2 %)
bem:
  omega_rad_s: [0.2, 2.0, 46]   # [min, max, count]: wave frequencies of the BEM (rad/s), every 0.04; min > 0
                                #   (capytaine's diffraction at ω = 0 is NaN); the hydro stage refuses a grid coarser
                                #   than the roll resonance's half-power half-width ζω_φ
  heading_deg: [0.0, 180.0, 13] # [min, max, count]: wave headings, every 15° (deg; 0 following, 180 head)
  long_wave_omega_rad_s: 0.03   # the ω → 0 check of the RAOs (heave → 1, pitch/roll → wave slope)
  long_wave_heading_deg: 45.0   #   at this heading (both slopes non-zero: not a multiple of 90; past 180 the model's
                                #   mirror of 360 − μ is checked)
  n_jobs: 2                     # capytaine processes (the machine's 2 cores)
  mesh_convergence: false       # true: also solve a 2× finer mesh (4× the panels; ~10× the time) and report
                                #   hydro.mesh_convergence.rao_peak_rel_change_max (the slow test runs it)
speed_mps: 5.14                 # ship speed of rao.parquet, the figures and the closed_form.* metrics, both models
                                #   (10 kn, as perry_ss6.yaml; the closed_form preset's own speed is not used here)
validation:                     # Hulme (1982) floating hemisphere, data/paper/hulme1982_heave.csv
  hemisphere_resolution: [20, 40]   # capytaine mesh_sphere (meridian, parallel) panels before clipping at z = 0
  ka_max: 3.0                   # compared over ka ≤ this: the hull's grid reaches ka = ω²(B/2)/g = 2.8
deck:
  name: flight_deck_landing_spot
  point_m: [-50.0, 0.0, 4.6]    # hull frame (origin on the waterline at mid-length): ASSUMED from the class's profile
                                #   drawings — the flight deck spans the aft ~25 m of the main deck (4.6 m freeboard,
                                #   depth_m − draft_m); its spot ~50 m aft of amidships (issue 28: "~50 m aft")
  rms_record_s: 7200.0          # the spectral-vs-time RMS check: a 2 h unfaded record of the trajectory's components
  rms_dt_s: 0.1                 #   sampled every 0.1 s (metric trajectory.spectral_vs_time_rms_rel_err_max); at least
                                #   1000 samples in the record
operability:                    # helicopter operations (pipeline/ship/deck.py)
  limits:                       # significant single amplitudes (SSA = 2σ) at the landing spot
    roll_deg: 5.0               # issue 28 / NATO STANAG 4154 helicopter-operation criteria as the issue quotes them
    pitch_deg: 3.0
    vertical_velocity_m_s: null # reported but no criterion: we could not check STANAG 4154's value
  heading_deg: [0.0, 345.0, 24] # wave headings of the polar grid (every 15°)
  speed_kn: [0.0, 5.0, 10.0, 15.0, 20.0, 25.0]   # ship speeds of the polar grid (FFG-7 top speed 29 kn)
