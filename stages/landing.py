"""Landing stage (issue 29): a drone watches the moving deck with its camera, waits for a quiet moment and lands.

The deck is the ship reference (trajectory=perry_ss6_bem) tracked by the rig under the configured controller on
the plant (landing.plant: ideal | twin, the sensors group's hardware twin fed plant.state_source); the drone hovers
above the pad, its camera frames run through the camera stage's estimator; each policy of landing.policies picks
the descent; the feet meet the deck, the drone rides the platform unannounced; the verdict uses the full-scale
limits scaled by the trajectory's scale factors. Monte Carlo over landing.landings seas (pipeline/landing/). Writes
landings.parquet (one row per landing and policy), the forecast comparison, the timeline, success-vs-wait and
touchdown-attitude figures and landing.mcap.
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np
import pandas as pd

from pipeline.engine.runner import StageContext, stage
from pipeline.landing import figures, montecarlo, scene, stats, twin
from pipeline.landing.setup import build, check_view, ship_model


def _plain(node: Any) -> dict:
    """A typed group's config as the plain dict the physics reads."""
    out: dict = node.as_dict()
    return out


@stage("landing", reads=("landing", "trajectory", "ship", "rig", "controller", "camera"),
       needs_if={"hydro": "trajectory.kind=ship_bem", "calibration": "landing.plant=twin"},
       reads_if={"sensors": "landing.plant=twin", "plant.state_source": "landing.plant=twin",
                 "plant.mocap": "landing.plant=twin"}, on_request=True)
def run(ctx: StageContext) -> dict:
    start = time.perf_counter()
    L, rig = ctx.cfg.landing, ctx.cfg.rig
    params, camera = _plain(ctx.cfg.trajectory), _plain(ctx.cfg.camera)
    bem = None if params["kind"] != "ship_bem" else (
        ctx.input("hydro"), _plain(ctx.cfg.ship), np.asarray(ctx.metrics("hydro")["hydrostatics"]["cog_m"]))
    hydro, spectral = ship_model(params, L.forecast.spectral_seed, bem)
    tw = None if L.plant != "twin" else twin.spec(    # its rates and the rig were checked: Landing.check_twin
        ctx.cfg.sensors.as_dict(), ctx.cfg.plain["rig"]["cable"], ctx.metrics("calibration"),
        ctx.input("calibration") / "metrics.json", ctx.cfg.plant.state_source, ctx.cfg.plant.mocap, L.twin_update_hz)
    setup = build(L, rig, ctx.cfg.controller, params, camera, hydro, spectral, tw)
    check_view(setup.camera, L, camera["focal_angles_deg"], float(3.0 * np.sqrt(0.5 * np.sum(spectral[0][:, 0] ** 2))))
    seeds = [L.seed + i for i in range(min(L.forecast.compare_seas, L.landings))]
    setup, compare = montecarlo.compare_forecasts(setup, seeds, L.processes)
    setup = montecarlo.with_forecast(setup, compare["pick"] if L.forecast.model == "auto" else L.forecast.model)
    f = L.forecast
    if f.calibration_seas:       # held out: the compare seas (scored by the landings, never fitted on)
        setup, compare["calibration"] = montecarlo.calibrate(
            setup, list(range(f.calibration_seed, f.calibration_seed + f.calibration_seas)), seeds, L.processes)
    rows, detail, estimation, deck = montecarlo.run(setup, L.processes)
    summary = stats.summary(rows, list(L.policies), stats.Censor.of(L.as_dict()))
    ctx.table("landings", pd.DataFrame(rows))
    lim = setup.limits
    ctx.figure("timeline", figures.timeline(detail, lim, np.asarray(rig.home_rpy), f"Sea {detail['seed']}"),
               f"Sea {detail['seed']}: the tracked deck's roll and pitch, the camera estimates, predictive's forecast "
               "for the contact instant, each policy's decision (dotted) and touchdown (solid); green: the limits; "
               "below: the cable tensions while tracking and (black) with the drone on deck")
    ctx.figure("success_vs_wait", figures.success_vs_wait(summary),
               f"Successful landings (95 % Wilson interval) against the mean wait, {L.landings} seas per policy")
    ctx.figure("touchdown_attitude", figures.attitude_histograms(rows, list(L.policies), lim),
               "Deck roll and pitch at touchdown per policy; dashed: the limits")
    shown = "predictive" if "predictive" in L.policies else L.policies[0]
    drone = L.drone_body()
    size = np.r_[np.ptp(drone.feet_m, axis=0), 2 * drone.com_height_m]
    with ctx.mcap() as out:
        for topic, schema, msg, t in scene.messages(detail, shown, rig, setup.top, size, setup.camera.cam,
                                                    setup.camera.deck, L.hover.altitude_m, L.output.mcap_rate_hz,
                                                    camera["output"]["mcap_scale"], camera["output"]["jpeg_quality"]):
            out.write(topic, schema, msg, t)
    return {"policies": summary, "forecast": {**compare, "used": setup.forecast}, "estimation": estimation,
            "deck": deck, "limits": {"roll_deg": float(np.degrees(lim.roll)), "pitch_deg": float(np.degrees(lim.pitch)),
                                     "vz_m_s": lim.vz, "lateral_m": lim.lateral,
                                     "translation_scale": float(params["ship"]["translation_scale"]),
                                     "rotation_scale": float(params["ship"]["rotation_scale"])},
            "plant": L.plant, **({"twin": {"sensors": ctx.cfg.sensors.name, "update_hz": L.twin_update_hz,
                                           "state_source": ctx.cfg.plant.state_source}} if setup.twin else {}),
            "payload": L.payload, "trajectory": params["name"], "controller": ctx.cfg.controller.name,
            "seeds": [L.seed, L.seed + L.landings - 1], "mcap_policy": shown, "seconds": time.perf_counter() - start}
