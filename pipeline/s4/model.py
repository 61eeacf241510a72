"""Model S4 as a Pinocchio model, placed in a pipe tilted by θ and rolled by φ (Fig. 6.11/6.12).

Two halves, each its own free-flyer tree, meeting at the body centre: (6.4) balances each half about
the centre with half the weight there and no force or moment passed across it, which is exactly two
free bodies. Half i (side s = −1 for i = 1, +1 for i = 2; geometry in ``pipeline.s4.geometry``):

    half_i (free flyer, body-half mass) ── sea_i (revolute, SEA shaft) ── drive_i (revolute, wheel)
                                       └── control_i (revolute about x, control wheel)

SEA axes are ±y so that a positive SEA torque presses the driving wheel onto its wall; drive axes +y,
control axes +x. Frames ``drive_contact_i`` / ``control_contact_i`` are the wheel–wall contact points.
World frame: z up. Pipe frame: x along the pipe axis, pitched up by θ; the robot rolls by φ about it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pipeline.s4.geometry import S4Params

HALVES = (1, 2)
SIDE = {1: -1, 2: 1}


@dataclass(frozen=True)
class MassDistribution:
    """Masses (kg): the body frame (both halves together) and, per side, arm, driving and control assembly.

    ``point_body`` puts each half's body mass at the body centre (the paper's point mass); otherwise each
    half is a uniform box of length l/2 and cross-section ``body_width`` × ``body_height``.
    """

    body: float
    arm: float = 0.0
    drive: float = 0.0
    control: float = 0.0
    point_body: bool = True
    body_width: float = 0.05
    body_height: float = 0.04

    @property
    def total(self) -> float:
        return self.body + 2 * (self.arm + self.drive + self.control)


def paper_masses(total: float) -> MassDistribution:
    """The paper's simplification: the whole mass as a point at the body centre, massless arms and wheels."""
    return MassDistribution(body=total)


def split_masses(total: float, arm_frac: float, drive_frac: float, control_frac: float,
                 body_width: float, body_height: float) -> MassDistribution:
    """A distributed model: per-side fractions of ``total``; the body frame gets the rest (sum = total)."""
    body = total * (1 - 2 * (arm_frac + drive_frac + control_frac))
    if body <= 0:
        raise ValueError("the per-side fractions leave no mass for the body frame")
    return MassDistribution(body, total * arm_frac, total * drive_frac, total * control_frac, False,
                            body_width, body_height)


@dataclass(frozen=True, eq=False)
class S4Model:
    """The Pinocchio model with its parameters; ``frame(name)`` gives a frame id."""

    params: S4Params
    masses: MassDistribution
    model: pin.Model

    def frame(self, name: str) -> int:
        if not self.model.existFrame(name):
            raise KeyError(f"no frame {name!r} in the S4 model")
        return self.model.getFrameId(name)

    def joint(self, name: str) -> int:
        return self.model.getJointId(name)

    def velocity_index(self, name: str) -> int:
        return self.model.joints[self.joint(name)].idx_v


def _se3(xyz: tuple[float, float, float], rot: np.ndarray | None = None) -> pin.SE3:
    return pin.SE3(np.eye(3) if rot is None else rot, np.array(xyz, dtype=float))


def _rot_x(a: float) -> np.ndarray:
    return pin.utils.rotate("x", a)


def _rot_y(a: float) -> np.ndarray:
    return pin.utils.rotate("y", a)


def _add_half(model: pin.Model, p: S4Params, m: MassDistribution, i: int) -> None:
    s = SIDE[i]
    root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), f"half_{i}")
    root_frame = model.addJointFrame(root, 0)
    if m.point_body:
        model.appendBodyToJoint(root, pin.Inertia(m.body / 2, np.zeros(3), np.zeros((3, 3))), pin.SE3.Identity())
    else:
        box = pin.Inertia.FromBox(m.body / 2, p.body_length / 2, m.body_width, m.body_height)
        model.appendBodyToJoint(root, box, _se3((s * p.body_length / 4, 0.0, 0.0)))
    # SEA shaft and arm: the arm points outwards and towards the driving wall at angle α.
    sea = model.addJoint(root, pin.JointModelRevoluteUnaligned(np.array([0.0, float(s), 0.0])),
                         _se3((s * p.c3, 0.0, -p.d4)), f"sea_{i}")
    sea_frame = model.addJointFrame(sea, root_frame)
    tip = (s * p.c1, 0.0, -p.arm_length * math.sin(p.arm_angle))
    rod = pin.Inertia.FromBox(m.arm, p.arm_length, 0.01, 0.005)
    model.appendBodyToJoint(sea, rod, _se3(tuple(0.5 * np.array(tip)), _rot_y(s * p.arm_angle)))
    drive = model.addJoint(sea, pin.JointModelRevoluteUnaligned(np.array([0.0, 1.0, 0.0])), _se3(tip), f"drive_{i}")
    drive_frame = model.addJointFrame(drive, sea_frame)
    model.appendBodyToJoint(drive, pin.Inertia.FromCylinder(m.drive, p.drive_radius, 0.03),
                            _se3((0.0, 0.0, 0.0), _rot_x(math.pi / 2)))
    model.addFrame(pin.Frame(f"drive_contact_{i}", drive, drive_frame,
                             _se3((0.0, 0.0, -p.drive_radius)), pin.FrameType.OP_FRAME))
    # Control wheel: n = (n_x, n_z) inwards from the shaft; axis along the body x (rolls the robot).
    centre = (s * p.body_length / 2, 0.0, p.sea_offset_z - p.d4)
    control = model.addJoint(root, pin.JointModelRevoluteUnaligned(np.array([1.0, 0.0, 0.0])), _se3(centre),
                             f"control_{i}")
    control_frame = model.addJointFrame(control, root_frame)
    model.appendBodyToJoint(control, pin.Inertia.FromCylinder(m.control, p.control_radius, 0.02),
                            _se3((0.0, 0.0, 0.0), _rot_y(math.pi / 2)))
    contact = (s * p.control_radius * math.cos(p.control_angle), 0.0, p.control_radius * math.sin(p.control_angle))
    model.addFrame(pin.Frame(f"control_contact_{i}", control, control_frame, _se3(contact),
                             pin.FrameType.OP_FRAME))


def build_model(p: S4Params, masses: MassDistribution) -> S4Model:
    """Both halves of S4 with the given mass distribution, gravity −g along the world z."""
    model = pin.Model()
    model.name = "model_s4"
    for i in HALVES:
        _add_half(model, p, masses, i)
    model.gravity.linear = np.array([0.0, 0.0, -p.gravity])
    return S4Model(p, masses, model)


def pipe_placement(theta: float) -> pin.SE3:
    """World ← pipe: the pipe axis (pipe x) pitched up by θ from the horizontal world x."""
    return pin.SE3(_rot_y(-theta), np.zeros(3))


def body_in_pipe(p: S4Params, phi: float, pipe_diameter: float) -> pin.SE3:
    """Pipe ← body: rolled by φ about the pipe axis, driving contacts on the wall at pipe z = −D/2 (φ = 0)."""
    z_body = p.d4 + p.c2 - pipe_diameter / 2
    rot = _rot_x(phi)
    return pin.SE3(rot, rot @ np.array([0.0, 0.0, z_body]))


def configuration(m: S4Model, theta: float, phi: float, pipe_diameter: float) -> np.ndarray:
    """q with both halves at the body pose in the pipe and every revolute joint at zero."""
    body = pipe_placement(theta) * body_in_pipe(m.params, phi, pipe_diameter)
    q = pin.neutral(m.model)
    for i in HALVES:
        idx = m.model.joints[m.joint(f"half_{i}")].idx_q
        q[idx:idx + 7] = pin.SE3ToXYZQUAT(body)
    return q


def frame_tree(m: S4Model, q: np.ndarray) -> list[tuple[str, str, pin.SE3]]:
    """(parent, child, parent ← child placement) for every frame but the universe (parent "world")."""
    model = m.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    names = ["world" if f.name == "universe" else f.name for f in model.frames]
    return [(names[f.parentFrame], names[k], data.oMf[f.parentFrame].actInv(data.oMf[k]))
            for k, f in enumerate(model.frames) if k > 0]
