# Design search (issue 17; pipeline/design/, stage `design`): which rig of the paper's family-plus-patterns to build.
# Fixed: the base rig's 0.45 m cube frame and 8 corner pulleys, its mass, tension limits and 1 mm cable (rig: d0).
# Free: platform width w, height h, attachment offset c = attach_offset_frac · w/2, the attachment pattern and,
# with pulley_travel_m > 0 (preset `design=pulley_travel`), each cable group's pulley travel along a frame member.
# `python -m pipeline experiment=design_search`.
defaults:
  - design_schema
  - _self_

seed: 0                  # seeds every trial's sampler (with the trial number)
n_trials: 240            # budget: trials of the study, the paper's seven designs (enqueued first) included
startup_trials: 24       # random trials before TPE models the front
workers: 2               # trials evaluated in parallel (processes; this machine has 2 cores)
storage: data/design/optuna.journal  # Optuna JournalStorage file (relative to the project root); a killed search
                         #   resumes from it. The study inside is named by the hash of this config.
grid_step_m: 0.03        # search grid (cell centres over the frame)
final_grid_step_m: 0.01  # finalists and the seven Table 3.2 designs: the paper's 1 cm grid
finalists_max: 5         # Pareto-set members re-evaluated at 1 cm and written as rig configs (with the lead objective:
                         #   the front's 5 largest leads, else spread along the front); each costs 2 re-evaluations
pulley_travel_m: 0.0     # pulleys move up to this far from their corner along one frame member (0: at the corners)
patterns: [cross, straight, tiers, per_cable]  # cross = D0's, straight, tiers = one kind per cable group,
                         #   per_cable = one kind per cable (kinds: pipeline/design/space.py)
held_out_orientations: 16  # finalists and the seven also scored on this many orientations drawn (design.seed) within
                           # the trajectory's Table 4.1 roll/pitch/yaw ranges: cases they were not chosen on
mass_model: parts       # candidates' mass, CoM, inertia from the base rig's parts (conf/rig/d0.yaml rig.platform.deck,
                         # hardware, parts; pipeline/rig/parts.py); builder constraints refuse a trial. fixed: the base
                         # mass as a solid cuboid (issue 17's search). The payload model: landing.payload
deck_thickness_m: 0.006  # candidates' deck plate (the base rig's material), ASSUMED 6 mm: D0's 25 mm block leaves no
                         # room under it for the electronics (they hang below it), a built design carries them inside
objectives: [worst_case_pct, reference_infeasible_pct, lead_over_seven_pp]  # lead_over_seven_pp (issue 30's
                         #   target): min over the cases of (feasible % - the seven Table 3.2 designs' best there), the
                         #   seven scored once per run on the search grid under the same conditions; with it the
                         #   finalists are the front's largest leads. Optional: wrench_worst_case_pct (2-30 N share)
ranges:
  width_m: [0.14, 0.24]          # the rigid drone (landing.drone) needs >= 0.14 m: of Table 3.2 only W2 0.15 inside
  height_m: [0.044, 0.08]        # the electronics need >= 0.0435 m under a 6 mm deck (no Table 3.2 design inside)
  attach_offset_frac: [0.0, 1.0] # c from the corner (0) to the edge midpoint (1); D0 0.5, C1 0.25, C2 0.75
reference:                       # the demanding periodic reference: the trajectory group's motion (Table 4.1)
  rotation_scale: 1.5            #   with roll, pitch, yaw × 1.5 (±15°, ±30°, ±7.5°)
  tension_min: 4.0               #   within 4–28 N: D0's 2–30 N with 2 N of margin at both ends
  tension_max: 28.0
  stride: 50                     # search: every 50th sample (50 ms at the trajectory's 1 ms)
  final_stride: 1                # finalists and the paper's designs: every sample
constraints:                     # a trial meets them or is ranked behind every trial that does
  worst_case_pct_min: 0.0
  reference_infeasible_pct_max: 100.0
