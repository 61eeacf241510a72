"""Hydro stage (issue 28): capytaine BEM of the `ship` hull → RAOs at the CoG, hydrostatics and their checks.

Writes rao.parquet (omega_rad_s, heading_deg, dof, amplitude, phase_rad at ship.speed_mps), the ship model as
radiation/excitation/matrices.parquet (what the trajectory stage's `ship_bem` kind reads back), figures (RAOs
beside the closed-form model, natural periods, the Hulme hemisphere check) and metrics: hydrostatics, the
hemisphere validation, the long-wave limits and, with ship.bem.mesh_convergence, the 2× mesh's RAO peak change.
"""
from __future__ import annotations

import numpy as np

from pipeline.engine.artifacts import ROOT
from pipeline.engine.runner import StageContext, stage
from pipeline.motion.names import DOFS
from pipeline.ship import bem, compare, hydro, store
from pipeline.ship.figures import hemisphere_figure, periods_figure, rao_figure
from pipeline.ship.response import rao_frame

HULME = ROOT / "data" / "paper" / "hydro_hulme1982_heave.csv"
SHOWN_DEG = hydro.SHOWN_DEG
FINE = hydro.FINE


@stage("hydro", reads=("ship",), on_request=True)
def run(ctx: StageContext) -> dict:
    config = ctx.cfg.ship
    ship = config.as_dict()
    hulme = hydro.hemisphere_reference(HULME, config.validation.ka_max)
    result = hydro.analyse(ship)
    model, vessel = result.model, result.vessel
    hydro.check_roll_resolved(model)
    for name, df in store.frames(model).items():
        ctx.table(name, df)
    heading_deg = hydro.grid(config.bem.heading_deg, "ship.bem.heading_deg")
    ctx.table("rao", rao_frame(model, model.coeffs.omega, heading_deg, float(config.speed_mps)))

    res = tuple(config.validation.hemisphere_resolution)
    a, b = bem.hemisphere_heave(1.0, res, hulme["ka"].to_numpy(), vessel.rho, vessel.g, int(config.bem.n_jobs))
    err_a = np.abs(a / hulme["added_mass"].to_numpy() - 1.0)
    err_b = np.abs(b / hulme["damping"].to_numpy() - 1.0)

    periods = hydro.natural_periods(model)
    preset = config.closed_form.as_dict()
    speed = float(config.speed_mps)
    _, box, _ = compare.closed_form(preset, speed)
    shown = np.deg2rad(np.array(SHOWN_DEG))
    h_bem = np.stack([model.rao(FINE, np.full(FINE.size, mu), speed) for mu in shown])
    h_box = np.stack([box.response(FINE, np.full(FINE.size, mu)) for mu in shown])
    ctx.figure("rao", rao_figure(FINE, list(SHOWN_DEG), h_bem, h_box,
                                 f"RAOs at the CoG, {config.name} at {speed:.2f} m/s: BEM (solid) vs closed form "
                                 "(dashed)"),
               f"RAO amplitude per DOF and heading at {speed:.2f} m/s: capytaine BEM of the {config.name} hull "
               f"(solid) beside the closed-form box-hull model of trajectory={preset['name']} (dashed, "
               "pipeline/motion/rao.py)")
    closed_periods = {DOFS[j]: preset["ship"]["rao"][DOFS[j]]["natural_period_s"] for j in hydro.RESTORED}
    ctx.figure("natural_periods", periods_figure(periods, closed_periods),
               "Natural periods: BEM (M + A(ω) and C from the mesh) beside the closed form's assumed values")
    ctx.figure("hemisphere", hemisphere_figure(hulme["ka"].to_numpy(), hulme["added_mass"].to_numpy(),
                                               hulme["damping"].to_numpy(), a, b),
               f"Floating hemisphere, heave: capytaine as set up here against Hulme (1982) Table 1, ka ≤ "
               f"{config.validation.ka_max}")

    gm_t, gm_l = vessel.gm()
    metrics = {
        "name": config.name, "panels": int(vessel.body.mesh.nb_faces), "lid_panels": int(vessel.body.lid_mesh.nb_faces),
        "omega_count": int(model.coeffs.omega.size), "heading_count": int(heading_deg.size),
        "hydrostatics": {"displacement_t": vessel.displacement / 1000.0, "cog_m": vessel.cog.tolist(), "gm_m": gm_t,
                         "gm_longitudinal_m": gm_l,
                         "cb": vessel.form.cb, "waterplane_area_m2": float(vessel.body.waterplane_area),
                         "kb_m": float(vessel.body.center_of_buoyancy[2] + vessel.form.draft),
                         "natural_period_s": periods,
                         "roll_damping_ratio_total": model.damping_ratio(3),
                         "roll_damping_ratio_radiation":
                             model.damping_ratio(3) - float(config.hull.roll_damping_ratio)},
        "validation": {"hemisphere": {"added_mass_rel_err_max": float(err_a.max()),
                                      "damping_rel_err_max": float(err_b.max()), "ka_max": float(hulme["ka"].max()),
                                      "points": int(len(hulme))}},
        "long_wave": {f"{k}_rel_err": v for k, v in hydro.long_wave(vessel, ship).items()},
        "closed_form": compare.per_dof(model, preset, FINE, speed),
    }
    if config.bem.mesh_convergence:
        metrics["mesh_convergence"] = hydro.mesh_convergence(ship, model)
    return metrics
