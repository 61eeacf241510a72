"""The drone landing on the hardware twin (pipeline/landing/twin.py, run_plant's payload) against statics written
out from the rig's geometry: after the rigid drone lands on a platform held at a tilted pose, the twin's TRUE cable
tensions balance the weight of the platform and the drone about the body origin (the drone's CoM from its config,
not from pipeline.rig.parts), so they changed by the drone's weight share; the run before the impact is the tracking
run's, bit for bit; the config's refusals across groups."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pipeline.control.plant import PlatformModel
from pipeline.control.simulate import Reference
from pipeline.engine.config import compose_group, compose_typed
from pipeline.errors import ConfigError
from pipeline.landing.contact import plastic_jump
from pipeline.landing.twin import TwinRig, TwinSpec
from pipeline.rig.config import build
from pipeline.rig.rotation import rotation_rpy
from pipeline.sensing.loadcell_model import LoadCellArray
from pipeline.sensing.params import twin_params
from tests.control.conftest import params as controller_params
from tests.rigs import preset

LAND_S, END_S = 2.0, 8.0
TILT = np.array([0.0, 0.0, 0.0, 0.08, -0.05, 0.02])     # the held pose about home: roll 4.6°, pitch -2.9°, yaw 1.1°


@pytest.fixture(scope="module")
def runs():
    """The paper_hardware twin (noise-free load cells, the controller fed the true state, 10 Hz) holding a tilted
    pose: without the drone, and with it landing at rest at 2 s; the rig and the drone's config."""
    rig = preset("d0")
    landing = compose_typed("landing", "drone_1kg", "payload=rigid")
    body = landing.active(rig).loaded
    sensors = compose_typed("sensors", "paper_hardware").as_dict()
    base = replace(twin_params(sensors, {"youngs_modulus_pa": rig.youngs_modulus, "diameter": rig.cable_diameter}),
                   update_hz=10.0)
    cells = LoadCellArray(np.array([-146.4, -79.2, -85.7, -134.2, -139.9, -81.5, -86.7, -79.1]),
                          np.array([1443782, 587084, 476585, 1495753, 890682, 220441, 857388, 787862], float),
                          np.zeros(8))
    twin = TwinRig(TwinSpec(base, cells, "truth", None), rig, body, PlatformModel(rig), controller_params("es_clf_qp"))
    t = np.arange(0.0, END_S + 1e-9, 0.001)
    pose = np.r_[rig.home, rig.home_rpy] + TILT
    ref = Reference(t, np.tile(pose, (len(t), 1)), np.zeros((len(t), 6)), np.zeros((len(t), 6)))
    free, _ = twin.run(ref, 0)
    carried, _ = twin.run(ref, 0, (LAND_S, lambda x: plastic_jump(x, rig, body, np.zeros(3))))
    return rig, landing, free, carried


def cable_wrench(rig, run, k):
    """Force and moment about the body origin of the TRUE tensions at tick k: τ_i along a_i − (p + R b_i)."""
    q = run.pose[0, k]
    R = rotation_rpy(q[3:])[0]
    arm = rig.attachments @ R.T
    u = rig.pulleys - (q[:3] + arm)
    f = run.tension[0, k][:, None] * u / np.linalg.norm(u, axis=1)[:, None]
    return f.sum(axis=0), np.cross(arm, f).sum(axis=0), R


def test_the_landed_drone_s_weight_is_carried_by_the_true_tensions(runs):
    """At rest after the landing, Σ τ u = −(M + m_d) g and Σ r × τ u = −Σ (R c) × m g over the platform and the
    drone (its CoM com_height_m above the deck's top face over the origin): to 1e-3 N / N·m (the residual the
    platform's creep leaves); the vertical force grew by m_d g."""
    rig, landing, free, carried = runs
    g = np.array([0.0, 0.0, -rig.gravity])
    md = landing.mass_kg
    r_drone = np.array([0.0, 0.0, rig.platform_box[2] + landing.drone.com_height_m])
    F0, M0, R0 = cable_wrench(rig, free, -1)
    F1, M1, R1 = cable_wrench(rig, carried, -1)
    np.testing.assert_allclose(F0, -rig.mass * g, atol=1e-3)
    np.testing.assert_allclose(M0, -np.cross(R0 @ rig.com, rig.mass * g), atol=1e-3)
    np.testing.assert_allclose(F1, -(rig.mass + md) * g, atol=1e-3)
    np.testing.assert_allclose(M1, -np.cross(R1 @ rig.com, rig.mass * g) - np.cross(R1 @ r_drone, md * g), atol=1e-3)
    assert F1[2] - F0[2] == pytest.approx(md * rig.gravity, abs=1e-3)
    assert np.linalg.norm(np.cross(R1 @ r_drone, md * g)) > 0.01    # the tilt makes the drone's moment count
    acc = np.abs(np.diff(carried.velocity[0, -50:], axis=0)).max() / (carried.t[1] - carried.t[0])
    assert acc < 0.05        # at rest, up to a slow creep (m/s², rad/s²): the balance is a static one


def test_before_the_impact_the_run_is_the_tracking_run(runs):
    """The re-run with the drone is the tracking run, bit for bit, up to the impact tick (the same draws, the same
    controller); the impact lands at the first tick at or after its time."""
    _, _, free, carried = runs
    k = carried.landed
    assert k == int(np.searchsorted(free.t, LAND_S - 1e-12))
    assert np.array_equal(free.pose[:, :k + 1], carried.pose[:, :k + 1])
    assert np.array_equal(free.tension[:, :k], carried.tension[:, :k])
    assert np.array_equal(free.desired[:, :k], carried.desired[:, :k])     # at k the update sees the jump
    assert free.landed == -1


def test_the_twin_landing_s_refusals_name_the_key():
    landing = compose_typed("landing", "drone_1kg", "payload=rigid", "plant=twin")
    sensors, plant, d0 = (compose_typed("sensors", "paper_hardware"), compose_typed("plant", "ideal"),
                          build(compose_group("rig", "d0")))
    es, mpc = compose_typed("controller", "es_clf_qp"), compose_typed("controller", "mpc", "horizon_s=0.12")
    mocap = replace(plant, state_source="mocap")
    landing.check_twin(sensors, d0, plant, es)
    landing.check_twin(sensors, d0, replace(mocap, mocap=replace(plant.mocap, latency_s=mpc.horizon_s * 0.99)), mpc)
    cases = [
        (replace(landing, twin_update_hz=30.0), sensors, d0, plant, "landing.twin_update_hz: 30 Hz does not divide"),
        (landing, replace(sensors, feedback="fused"), d0, plant, "sensors.feedback: landing.plant=twin runs"),
        (replace(landing, payload="point_mass"), sensors, d0, plant, "landing.payload: landing.plant=twin carries"),
        (landing, sensors, d0, replace(plant, state_source="mocap", mocap=replace(plant.mocap, rate_hz=33.0)),
         "plant.mocap.rate_hz: 33 Hz does not divide"),
        (landing, sensors, build(compose_group("rig", "ipanema_2")), plant, "landing.plant: twin needs the seed's"),
    ]
    cases = [(*c[:4], es, c[4]) for c in cases] + [
        (landing, sensors, d0, replace(mocap, mocap=replace(plant.mocap, latency_s=mpc.horizon_s)), mpc,
         "plant.mocap.latency_s: "),
    ]
    for lnd, sns, rig, plt, ctl, start in cases:
        with pytest.raises(ConfigError) as exc:
            lnd.check_twin(sns, rig, plt, ctl)
        assert str(exc.value).startswith(start) and "\n" not in str(exc.value), str(exc.value)
