"""The workspace's gravity wrench with the landed drone on deck (``workspace.drone_on_deck``; pipeline.rig.parts.
carried): against Pinocchio's generalized gravity of the combined body, a hand wrench, and the stage's metrics."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pipeline.engine.config import compose_group
from pipeline.rig import rig_from_dict
from pipeline.rig.parts import carried
from pipeline.rig.rotation import rotation_rpy
from pipeline.rig.statics import gravity_wrench
from pipeline.rig.workspace import check_poses
from tests.helpers import metrics, run_in_process

LANDING = compose_group("landing", "drone_1kg")
RIGID = {**LANDING, "payload": "rigid"}
RPY = np.deg2rad([[0.0, 0.0, 0.0], [30.0, 5.0, 2.0], [-12.0, 20.0, 45.0]])


def _pinocchio_gravity(rig, drone_com, drone_inertia, R):
    """Free-flyer with the platform's and the drone's spatial inertias on its one body: generalized gravity (the
    wrench that holds it, body axes) rotated into the world frame."""
    model = pin.Model()
    model.gravity.linear = np.array([0.0, 0.0, -rig.gravity])
    j = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "platform")
    model.appendBodyToJoint(j, pin.Inertia(rig.mass, np.asarray(rig.com), np.asarray(rig.inertia)), pin.SE3.Identity())
    model.appendBodyToJoint(j, pin.Inertia(1.0, np.asarray(drone_com), np.asarray(drone_inertia)), pin.SE3.Identity())
    data = model.createData()
    q = np.r_[np.zeros(3), pin.Quaternion(R).coeffs()]
    g = pin.computeGeneralizedGravity(model, data, q)
    return np.r_[R @ g[:3], R @ g[3:]]


@pytest.mark.parametrize("model, height", [("fixed", None), ("parts", 0.06)])
def test_rigid_drone_gravity_matches_pinocchio(model, height):
    room = [f"platform.height={height}", "platform.deck.thickness_m=0.006", "platform.width=0.15",
            "platform.attach_offset=0.0375"]
    over = [f"platform.mass_model={model}", *(room if height else [])]
    rig = rig_from_dict(compose_group("rig", "d0", *over))
    top = rig.platform_box[2]
    drone_com = [0.0, 0.0, top + RIGID["drone"]["com_height_m"]]
    both = carried(rig, RIGID)
    for rpy in RPY:
        R = rotation_rpy(rpy)[0]
        ref = _pinocchio_gravity(rig, drone_com, RIGID["drone"]["inertia_kgm2"], R)
        np.testing.assert_allclose(gravity_wrench(both, R=R[None])[0], ref, atol=1e-12)


def test_rigid_drone_hand_wrench_and_the_map_uses_it():
    """D0 (CoM at the origin) + 1 kg 4 cm above its 12.5 mm top: c = 1 x 0.0525 / 1.858 on z; rolled 30 deg the
    cables hold Fz = 1.858 g and Mx = -m g c_z sin 30 = -1 x 9.81 x 0.0525 / 2 N m (the CoM swings to -y)."""
    rig = rig_from_dict(compose_group("rig", "d0"))
    both = carried(rig, RIGID)
    R = rotation_rpy(np.deg2rad([30.0, 0.0, 0.0]))[0]
    hand = np.array([0.0, 0.0, 1.858 * 9.81, -9.81 * 0.0525 * 0.5, 0.0, 0.0])
    np.testing.assert_allclose(gravity_wrench(both, R=R[None])[0], hand, atol=1e-12)
    point = carried(rig, LANDING)            # point_mass: 1.858 kg at the CoM, no moment
    np.testing.assert_allclose(gravity_wrench(point, R=R[None])[0], [0, 0, 1.858 * 9.81, 0, 0, 0], atol=1e-12)
    assert carried(rig, {**RIGID, "mass_kg": 0.0}) is rig
    # the map's static and wrench-feasible verdicts are those of the hand wrench on the platform alone
    p = np.stack(np.meshgrid(*[np.linspace(-0.15, 0.15, 7)] * 2, np.linspace(0.08, 0.37, 7)), -1).reshape(-1, 3)
    cols = ["wrench_feasible", "capacity_margin"]
    loaded_v = check_poses(both, p, R, evaluate=cols)
    hand_v = check_poses(rig, p, R, wrench=hand, evaluate=cols)
    for k in ("static", "wrench", *cols):
        np.testing.assert_array_equal(loaded_v[k], hand_v[k])
    alone = check_poses(rig, p, R, evaluate=cols)
    assert not np.array_equal(alone["capacity_margin"], loaded_v["capacity_margin"])


def test_stage_reports_the_carried_platform(tmp_path):
    small = ("stages=[workspace]", "workspace.grid_step_m=0.09", "workspace.cases=[[30,0,0]]", "workspace.fcl_sample=0",
             "workspace.trends_grid_step_m=0", "workspace.drone_on_deck=true", "landing.payload=rigid")
    run_in_process(*small, cache_dir=tmp_path / "cache", run_dir=tmp_path / "run")
    m = metrics(tmp_path / "run", "workspace")
    d = m["drone_on_deck"]
    assert d["payload"] == "rigid" and d["mass_kg"] == pytest.approx(1.858)
    np.testing.assert_allclose(d["com_m"], [0.0, 0.0, 0.0525 / 1.858], atol=1e-15)
    assert m["rig"]["mass_kg"] == 0.858    # the rig's own mass model is reported as before
