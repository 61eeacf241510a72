"""A plant the actuator model describes exactly (test helper): the rigid-body platform (pipeline/control/plant.py,
RK4 every 1 ms) fed the realised tensions of ṡ = (g u(t − d) − s) / T, τ = c + s, integrated exactly per plant step
(lag_model.segment, the delayed command held over the step, d a whole number of plant steps), its mean over the
step applied. Scores: S on the periodic yardstick, the realised tensions' range."""
from __future__ import annotations

import numpy as np

from pipeline.control.base import TensionController, pose_error
from pipeline.control.lag_model import LagModel, segment
from pipeline.control.plant import Plant
from pipeline.control.simulate import Reference


def run_lagged(plant: Plant, controller: TensionController, ref: Reference, lag: LagModel) -> dict:
    dt = plant.dt
    n_sub = int(round(1.0 / (controller.rate_hz * dt)))
    lag_steps = int(round(lag.delay_s / dt))
    assert abs(lag_steps * dt - lag.delay_s) < 1e-12, "the delay must be whole plant steps"
    N, m = len(ref.t), plant.model.rig.m
    R = ref.stacked
    x = np.r_[ref.pose[0], ref.vel[0]]
    X, felt = np.empty((N, 12)), np.empty((N - 1, m))
    X[0] = x
    controller.reset()
    controller.preview(ref)
    cmds: list[np.ndarray] = []
    s = anchor = None
    for j in range(N - 1):
        if j % n_sub == 0:
            cmds.append(np.asarray(controller.step(ref.t[j], X[j], R[j]), dtype=float))
            if s is None:                                  # at rest at the first command
                s, anchor = lag.gain * cmds[0], (1.0 - lag.gain) * cmds[0]
        i = (j - lag_steps) // n_sub                       # the command the actuators act on in this step
        u = cmds[max(i, 0)] if j >= lag_steps else cmds[0]
        s, integral = segment(s, u, dt, lag.gain, lag.time_constant_s)
        felt[j] = anchor + integral / dt
        X[j + 1] = plant.advance(X[j], felt[j], np.full(1, plant.model.rig.mass))[-1]
    return {"x": X, "felt": felt, "err": pose_error(X[:, :6], ref.pose)}


def S(err: np.ndarray, stick: np.ndarray) -> float:
    return float(np.sum(np.mean(err ** 2, axis=0) / stick ** 2))
