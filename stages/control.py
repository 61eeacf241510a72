"""Control stage (seed Ch. 2, §4.1): closed-loop simulation of the platform following the trajectory.

The controller (controller=es_clf_qp | clf_qp_paper | pd_tension_distribution | mpc) sets the m cable tensions at
controller.rate_hz; the rigid-body plant integrates with RK4 every controller.plant_dt_s; the drone of the
landing group lands at landing.time_s. Writes states.parquet (plant grid), steps.parquet (control steps),
Figs 4.4–4.6-style plots, control.mcap and the metrics of Table 4.2 plus the QP record, the CLF check on the plant
and the landing response (pipeline/control/record.py).

The comparison (plant group, issue 27 / issue 31 §5; pipeline/control/cases.py): every controller of plant.compare on
the ideal plant and, with plant=twin, on the identified hardware twin of the sensors group at each interface rate of
plant.update_hz (the actuator model identified from the twin's step responses first): metrics ``cases``, cases.csv,
ideal_errors.parquet (the ideal plant's errors per controller, for the bound stage), Fig. cases_errors.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from pipeline.control import cases as C
from pipeline.control import record as R
from pipeline.control.factory import make_controller
from pipeline.control.figures import cases_errors_figure
from pipeline.control.plant import Plant, PlatformModel
from pipeline.control.plant_config import TWIN_NEEDS
from pipeline.control.simulate import Reference, simulate
from pipeline.engine.runner import StageContext, stage
from pipeline.errors import StageError
from pipeline.motion.trajectory import Trajectory
from pipeline.sensing.setup import TwinPlant, twin_plant


def _twin(ctx: StageContext, model: PlatformModel) -> TwinPlant:
    """plant=twin's twin (its rates and the rig's load cells were checked with the config: PlantConfig.check_twin)."""
    return twin_plant(ctx.cfg.rig, model, ctx.cfg.sensors, ctx.cfg.plain["rig"]["cable"], ctx.metrics("calibration"),
                      ctx.input("calibration") / "metrics.json", *TWIN_NEEDS)


@stage("control", reads=("rig", "controller", "landing.mass_kg", "landing.time_s", "landing.announced",
                         "landing.payload", "landing.drone", "plant"), needs=("trajectory",),
       reads_if={"sensors": "plant.kind=twin"}, needs_if={"calibration": "plant.kind=twin"})
def run(ctx: StageContext) -> dict:
    params, rig, pcfg = ctx.cfg.controller, ctx.cfg.rig, ctx.cfg.plant
    traj = Trajectory.from_frame(ctx.read_table("trajectory", "trajectory"))
    traj_name = ctx.metrics("trajectory").get("name", "")
    landing = ctx.cfg.landing.active(rig)
    model = PlatformModel(rig)
    plant = Plant(model, float(params.plant_dt_s))
    twin = _twin(ctx, model) if pcfg.kind == "twin" else None
    controller = make_controller(params, rig, model)
    home = np.r_[rig.home, rig.home_rpy]
    ref = Reference(traj.t, traj.pose + home, traj.vel, traj.acc).resample(plant.dt)
    sim = simulate(plant, controller, ref, landing)
    if not np.all(np.isfinite(sim.x)):
        j = int(np.argwhere(~np.isfinite(sim.x))[0, 0])
        raise StageError(f"control: plant state non-finite at t = {sim.t[j]:.3f} s")

    rec = R.run_record(sim, ref, controller, params, model, plant.dt, landing, traj_name, ctx.cfg.landing.payload)
    ctx.table("states", R.states_table(sim, ref, rec.err))
    ctx.table("steps", R.steps_table(sim), missing=("delta",))
    with ctx.mcap() as out:
        R.write_mcap(out, sim, ref, rig)
    cmp = C.comparison(pcfg, params, sim, model, ref, rec.landing, twin, ctx.cfg.sensors if twin else None, ctx.rng)
    for name, fig, caption in [*R.run_figures(sim, rec, rig, params, traj_name), *cmp.figures]:
        ctx.figure(name, fig, caption)
    ctx.csv("cases", pd.json_normalize(cmp.cases))
    ctx.table("ideal_errors", C.ideal_errors_table(cmp.cases, cmp.traces))
    ctx.figure("cases_errors", cases_errors_figure(cmp.traces, rec.landing, f"Tracking error per case on "
                                                   f"'{traj_name}'"),
               "Tracking error per DOF of every controller × plant × interface rate (plant group)")
    return {**rec.metrics, **cmp.metrics}
