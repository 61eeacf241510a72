"""Feasible workspace (seed Ch. 3, algorithm of Fig. 3.7): static feasibility and interference per pose.

A pose is *feasible* when some tau >= 0 balances the platform's weight (eqs. (3.1)-(3.3)) and no cable
touches another cable (eq. (3.4), as segments), the platform (§3.1.3), a frame member, or an extra
mesh (a payload; FCL). The tension-limited variant (tension_min <= tau <= tension_max,
"wrench") is reported beside it. Everything is vectorised over poses and processed in chunks.
"""
from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from pipeline.rig.capacity import capacity_margin, wrench_closure
from pipeline.rig.collision import CollisionScene, frame_members
from pipeline.rig.conditions import CAPACITY, COLUMNS, CONDITIONS, CONTACTS, PAPER_CONDITIONS
from pipeline.rig.feasibility import TensionSpace, feasible_in, free_cables, tension_space
from pipeline.rig.geometry import Rig
from pipeline.rig.interference import (
    GAP_M,
    TOUCH_M,
    TRIM_M,
    box_box_slack,
    cable_cable,
    cable_pairs,
    cable_platform,
    frame_contact,
    in_box,
    member_boxes,
    platform_clearance,
    platform_points,
    segment_distance,
)
from pipeline.rig.kinematics import cable_vectors, structure_matrix
from pipeline.rig.rotation import rotation_rpy, rotation_xyz
from pipeline.rig.statics import gravity_wrench

KEYS = ("static", "wrench", "cable_cable", "line_cable_cable", "cable_platform", "frame", "mesh", "floor", "feasible")
"""Boolean verdicts :func:`check_poses` returns by default (frame/mesh False where not checked)."""


def grid_axes(bounds: np.ndarray, step: float | np.ndarray, kind: str = "cells") -> tuple[np.ndarray, ...]:
    """The three coordinate axes of :func:`grid_positions`; ``step`` one spacing or one per axis (3,)."""
    bounds = np.asarray(bounds, dtype=float)
    steps = np.broadcast_to(np.asarray(step, dtype=float), (3,))
    axes = []
    for (lo, hi), h in zip(bounds, steps, strict=True):
        n = int(np.floor((hi - lo) / h + 1e-9))
        if kind == "cells":
            axes.append((np.arange(n) - (n - 1) / 2.0) * h + (lo + hi) / 2.0)
        elif kind == "nodes":
            axes.append((np.arange(n + 1) - n / 2.0) * h + (lo + hi) / 2.0)
        else:
            raise ValueError(f"grid_positions: kind must be 'cells' or 'nodes', got {kind!r}")
    return tuple(axes)


def grid_positions(bounds: np.ndarray, step: float | np.ndarray, kind: str = "cells") -> np.ndarray:
    """Body-origin positions (G,3) filling the box ``bounds`` [[x0, x1], [y0, y1], [z0, z1]] at spacing ``step``
    (one value, or one per axis), x slowest, z fastest.

    ``kind="cells"``: the centres of the n_k = floor(extent_k/step) cells per axis (centred in the box),
    each standing for its share of the volume -- Table 3.2 reports a volume percentage (the paper's 0.45 m
    cube at 1 cm: 45^3 = 91 125 points). ``kind="nodes"``: the n_k + 1 grid nodes per axis including the faces
    (CASPR's grids: x in [-4, 4] at 0.1 m is 81 nodes).
    """
    return mesh_positions(grid_axes(bounds, step, kind))


def mesh_positions(axes: Sequence[np.ndarray]) -> np.ndarray:
    """(G,3) all combinations of three coordinate axes, x slowest, z fastest."""
    x, y, z = np.meshgrid(*axes, indexing="ij")
    return np.column_stack([x.ravel(), y.ravel(), z.ravel()])


def case_rotation(angles_deg: Sequence[float], euler: str = "rpy") -> np.ndarray:
    """(3,3) rotation of one case: ``rpy`` [roll, pitch, yaw] (R = Rz Ry Rx) or CASPR's ``xyz`` (R = Rx Ry Rz)."""
    q = np.deg2rad(np.asarray(angles_deg, dtype=float))
    if euler == "rpy":
        return rotation_rpy(q)[0]
    if euler == "xyz":
        return rotation_xyz(q)[0]
    raise ValueError(f"euler must be 'rpy' or 'xyz', got {euler!r}")


def below_floor(rig: Rig, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    """(N,) bool: some platform point (box corner, or attachment without a box) lies below z = floor_z by more
    than TOUCH_M (resting on the floor is allowed); all False for a rig without a floor. R (3,3) or (N,3,3)."""
    if rig.floor_z is None:
        return np.zeros(len(p), dtype=bool)
    z = p[:, None, 2] + np.einsum("...j,kj->...k", np.asarray(R)[..., 2, :], platform_points(rig))
    return np.any(z < rig.floor_z - TOUCH_M, axis=-1)


def _subset(space: TensionSpace, mask: np.ndarray) -> TensionSpace:
    return TensionSpace(space.tau0[mask], space.V[mask], space.full_rank[mask])


def _chunk(rig: Rig, p: np.ndarray, R: np.ndarray, wrench: np.ndarray, partitions: tuple[tuple[int, ...], ...],
           need: set[str], required: np.ndarray | None) -> dict[str, np.ndarray]:
    """The analytic verdicts in ``need`` for one block of poses; R (n,3,3), or (3,3) shared by the block."""
    n = len(p)
    J = structure_matrix(rig, p, R)     # a shared R (3,3) is rotated once, not once per pose
    out: dict[str, np.ndarray] = {}
    gate = np.ones(n, dtype=bool)
    if need & {"static", "wrench", *CAPACITY}:    # the capacity entries are evaluated on static poses only
        space = tension_space(J, wrench, partitions)
        gate = feasible_in(space)
        if "static" in need:
            out["static"] = gate
        if "wrench" in need:
            out["wrench"] = np.zeros(n, dtype=bool)
            out["wrench"][gate] = feasible_in(_subset(space, gate), rig.tension_min, rig.tension_max)
    if need & {"cable_cable", "line_cable_cable", "cable_platform"}:
        u = J[:, :3].transpose(0, 2, 1)
        if need & {"cable_cable", "line_cable_cable"}:
            start = rig.pulleys[None] - cable_vectors(rig, p, R if R.ndim == 3 else R[None])
            out["cable_cable"], out["line_cable_cable"] = cable_cable(rig, start, u)
        if "cable_platform" in need:
            out["cable_platform"] = (cable_platform(rig, u @ R if R.ndim == 2 else np.einsum("nji,nkj->nki", R, u))
                                     if rig.platform_box is not None else np.zeros(n, dtype=bool))
    if "floor" in need:
        out["floor"] = below_floor(rig, p, R)
    # both imply static (tension_min >= 0; a positively spanning J holds any wrench): test only the static
    # poses (the margin is NaN elsewhere, whichever other conditions were asked for)
    if need & set(CAPACITY):
        Jg = J[gate]
        if "wrench_closure" in need:
            out["wrench_closure"] = np.zeros(n, dtype=bool)
        if need & {"wrench_feasible", "capacity_margin"}:   # closure from the same facet blocks
            cap = capacity_margin(Jg, np.broadcast_to(wrench, (n, 6))[gate], rig.tension_min, rig.tension_max,
                                  required, closure="wrench_closure" in need)
            out["wrench_feasible"], out["capacity_margin"] = np.zeros(n, dtype=bool), np.full(n, np.nan)
            out["wrench_feasible"][gate], out["capacity_margin"][gate] = cap.feasible, cap.margin
            if cap.closure is not None:
                out["wrench_closure"][gate] = cap.closure
        elif "wrench_closure" in need:
            out["wrench_closure"][gate] = wrench_closure(Jg)
    return out


def _failed(out: dict[str, np.ndarray], name: str) -> np.ndarray:
    return out[name] if name in CONTACTS else ~out[name]


def check_poses(rig: Rig, p: np.ndarray, R: np.ndarray, wrench: np.ndarray | None = None,
                chunk: int | None = None, frame_section: float | None = None,
                scene: CollisionScene | None = None, *, floor: bool = False,
                conditions: Sequence[str] | None = None, evaluate: Sequence[str] = (),
                required_wrench: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Per-pose verdicts; p (N,3) world positions of the body origin, R (N,3,3) rotations or one (3,3).

    ``wrench`` (6,): what the cables must supply, default the platform weight (eq. (1.4) at rest, CoM offset
    included, at each pose's R). "cable_platform" needs the rig's platform box (False everywhere without one).
    ``frame_section``: side of the square frame members (None: no members). ``scene``: FCL model of
    extra meshes (payload, ...). Members and meshes are checked only on the poses that pass every other
    selected condition except the floor -- the only ones they can change -- and are False elsewhere.
    ``conditions``: names from CONDITIONS whose AND is "feasible" (default PAPER_CONDITIONS, plus "floor"
    when ``floor``); ``evaluate``: CAPACITY entries to compute without requiring them;
    ``required_wrench``: half-widths (6,) of the box around ``wrench`` for wrench_feasible/capacity_margin.
    ``chunk``: poses per vectorised block (``workspace.chunk``; None: all at once), which changes no verdict.
    Returns arrays (N,) of the selected conditions, the ``evaluate`` entries and "feasible"; with
    ``conditions=None`` (the seed's map) all of KEYS -- "static" (tau >= 0 exists), "wrench" (within the tension
    limits, the closed-form test of the gravity wrench alone), "cable_cable" (segment distance), "line_cable_cable" (the
    paper's line distance (3.4), for comparison), "cable_platform", "frame", "mesh", "floor" (platform below
    the floor plane), "feasible" ("feasible_without_floor" too when "floor" is a condition) -- and the CAPACITY
    entries asked for ("capacity_margin" float, N; NaN where not static: wrench feasibility and closure both
    imply static (tension_min >= 0), so they are tested
    only on static poses and are False elsewhere).
    """
    p = np.asarray(p, dtype=float).reshape(-1, 3)
    R = np.asarray(R, dtype=float)
    R = R[0] if R.ndim == 3 and len(R) == 1 else R      # one rotation for all poses: kept (3,3)
    legacy = conditions is None
    if conditions is None:
        conditions = PAPER_CONDITIONS + (("floor",) if floor else ())
    unknown = [c for c in (*conditions, *evaluate) if c not in (CONDITIONS if c in conditions else COLUMNS)]
    if unknown:
        raise ValueError(f"check_poses: unknown condition(s) {unknown}; choose from {list(CONDITIONS)}")
    need = set(conditions) | set(evaluate) | (set(KEYS) - {"feasible"} if legacy else set())
    if "wrench_feasible" in need:
        need.add("capacity_margin")
    order = {k: i for i, k in enumerate(dict.fromkeys(COLUMNS + KEYS))}     # the same column order in every process
    out: dict[str, np.ndarray] = {k: np.zeros(len(p), dtype=bool) for k in sorted(need, key=order.__getitem__)
                                  if k not in ("frame", "mesh")}
    out.update({k: np.zeros(len(p), dtype=bool) for k in ("frame", "mesh") if k in need})
    if "capacity_margin" in need:
        out["capacity_margin"] = np.full(len(p), np.nan)
    partitions = free_cables(structure_matrix(rig, rig.home, rotation_rpy(rig.home_rpy))[0])
    chunk = chunk or max(len(p), 1)
    for s in range(0, len(p), chunk):
        Rs = R if R.ndim == 2 else R[s:s + chunk]
        f = gravity_wrench(rig, R=Rs) if wrench is None else np.asarray(wrench, dtype=float)
        part = _chunk(rig, p[s:s + chunk], Rs, f, partitions, need, required_wrench)
        for k in out.keys() & part.keys():
            out[k][s:s + chunk] = part[k]
    at = (lambda idx: R[None]) if R.ndim == 2 else (lambda idx: R[idx])   # a shared R stays one (1,3,3)
    clear = np.ones(len(p), dtype=bool)
    for c in conditions:
        if c not in ("frame", "mesh", "floor"):
            clear &= ~_failed(out, c)
    if frame_section is not None and "frame" in need:
        todo = np.nonzero(clear)[0]
        todo = todo[~_platform_inside(rig, p[todo], at(todo))]
        out["frame"][todo] = frame_contact(rig, frame_section, p[todo], at(todo))
        clear &= ~out["frame"] if "frame" in conditions else True
    if scene is not None and scene.obstacles and "mesh" in need:
        todo = np.nonzero(clear)[0]
        out["mesh"][todo] = scene.check(p[todo], R if R.ndim == 2 else R[todo], which=("obstacle",))["obstacle"]
        clear &= ~out["mesh"] if "mesh" in conditions else True
    if "floor" in conditions:
        out["feasible_without_floor"] = clear.copy()
        clear &= ~out["floor"]
    out["feasible"] = clear
    return out


def _platform_inside(rig: Rig, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Platform (its box, or its attachment points without one) strictly inside the frame box shrunk by GAP_M:
    then neither it nor any cable (both ends in the closed box, hence all of it) can reach a frame member,
    which lies outside the box. R (N,3,3), or one (1,3,3) for all poses."""
    world = p[:, None, :] + np.einsum("nij,kj->nki", R, platform_points(rig))
    return np.all(in_box(world, rig.bounds, GAP_M), axis=1)


COMPARED = ("cable_cable", "cable_platform", "frame")
"""Fast-path verdicts compared with the FCL reference."""


def contact_checks(rig: Rig) -> tuple[str, ...]:
    """The cable checks of COMPARED that apply to ``rig`` (cable-platform needs its platform box)."""
    return ("cable_cable",) + (("cable_platform",) if rig.platform_box is not None else ())

TIE_M = 1e-7
"""A disagreement with FCL whose analytic margin is within this distance of the contact threshold is a
tie: decided by round-off or FCL's own tolerance (its capsule test misjudged 25 nm here)."""


@dataclass(frozen=True)
class CaseMap:
    """One rotation case over the grid: the verdicts of :func:`check_poses` and the FCL comparison."""

    rpy_deg: tuple[float, ...]     # (3,)
    verdicts: dict[str, np.ndarray]
    fcl: dict[str, dict[str, int]]     # per compared check: {"agree", "ties", "fast_only", "fcl_only"}
    fcl_poses: int
    differ: list[dict]                 # the sampled poses where fast path and FCL disagree
    euler: str = "rpy"                 # convention of the angles in ``rpy_deg`` (rpy, or CASPR's xyz)
    evaluated: int = 0                 # poses actually checked (< grid size with refinement)


def fcl_reference(rig: Rig, p: np.ndarray, R: np.ndarray, frame_section: float | None) -> dict[str, np.ndarray]:
    """FCL verdicts (pipeline.rig.collision) at poses (p, R) for the checks in COMPARED."""
    scene = CollisionScene(rig, (frame_members(rig.bounds, frame_section),) if frame_section else ())
    ref = scene.check(p, R, contact_checks(rig) + (("obstacle",) if frame_section else ()))
    if frame_section:
        ref["frame"] = ref.pop("obstacle")
    return ref


def contact_margins(rig: Rig, p: np.ndarray, R: np.ndarray, frame_section: float | None) -> dict[str, np.ndarray]:
    """Signed distance (m) of each analytic verdict from its threshold (< 0: contact) at poses (p, R):
    min segment distance - d; TRIM_M * min platform clearance - GAP_M; platform-member SAT slack."""
    R = R if R.ndim == 3 else R[None]          # (N,3,3) or one shared (1,3,3)
    lv = cable_vectors(rig, p, R)
    start = rig.pulleys[None] - lv
    u = lv / np.linalg.norm(lv, axis=-1, keepdims=True)
    pairs = cable_pairs(rig)
    i, j = pairs[:, 0], pairs[:, 1]
    seg = segment_distance(start[:, i], rig.pulleys[i][None], start[:, j], rig.pulleys[j][None])
    out = {"cable_cable": seg.min(axis=1) - rig.cable_diameter}
    if rig.platform_box is not None:
        clearance = platform_clearance(rig, np.einsum("nji,nkj->nki", R, u))
        out["cable_platform"] = TRIM_M * clearance.min(axis=1) - GAP_M
    if frame_section and rig.platform_box is not None:   # without a box only the cables meet the frame: no tie margin
        lo, hi = member_boxes(rig.bounds, frame_section)
        out["frame"] = box_box_slack(p, R, rig.platform_box, lo, hi)
    elif frame_section:
        out["frame"] = np.full(len(p), np.inf)
    return out


def agreement(fast: dict[str, np.ndarray], ref: dict[str, np.ndarray],
              margin: dict[str, np.ndarray]) -> dict[str, dict[str, int]]:
    """Per check: poses where fast and reference agree, disagree at a tie (|margin| <= TIE_M), and where
    only one of them reports contact beyond that."""
    out = {}
    for k in ref:
        tie = (fast[k] != ref[k]) & (np.abs(margin[k]) <= TIE_M)
        out[k] = {"agree": int(np.sum(fast[k] == ref[k])), "ties": int(tie.sum()),
                  "fast_only": int(np.sum(fast[k] & ~ref[k] & ~tie)), "fcl_only": int(np.sum(~fast[k] & ref[k] & ~tie))}
    return out


def refine_grid(evaluate: Callable[[np.ndarray], dict[str, np.ndarray]], axes: Sequence[np.ndarray],
                levels: int, keys: Sequence[str] | None = None) -> tuple[dict[str, np.ndarray], int]:
    """Verdicts on the grid of ``axes`` (x slowest) from a coarse grid refined where it disagrees.

    The grid is padded (beyond its upper ends, same spacing) to 2^L c + 1 nodes per axis, L = ``levels``.
    Level 0 evaluates every 2^L-th node. Each level halves the stride s: a new node (on the s/2 lattice,
    not on the s lattice) is evaluated when some s-cell whose closure holds it has corners that disagree in
    any boolean verdict of ``keys`` (default: all); otherwise it takes that cells' common verdicts (other
    boolean columns are copied from a corner; floats such as capacity_margin become NaN: not evaluated). Exact
    wherever the verdicts' regions contain no feature smaller than a coarse cell between agreeing corners.
    Returns (flat arrays on the original grid, poses evaluated).
    """
    n = [len(a) for a in axes]
    if min(n) < 2 or levels < 1:
        raise ValueError(f"refine_grid: need >= 2 nodes per axis and levels >= 1, got {n}, {levels}")
    S = 2 ** levels
    size = [S * -(-(k - 1) // S) + 1 for k in n]
    pad = [a[0] + (a[1] - a[0]) * np.arange(k) for a, k in zip(axes, size, strict=True)]
    out: dict[str, np.ndarray] = {}
    count = 0

    def run(view_of: Callable[[np.ndarray], np.ndarray], mask: np.ndarray, h: int) -> None:
        nonlocal count
        i, j, k = np.nonzero(mask)
        res = evaluate(np.column_stack([pad[0][i * h], pad[1][j * h], pad[2][k * h]]))
        count += len(i)
        for key, v in res.items():
            if key not in out:
                out[key] = np.full(size, np.nan) if v.dtype.kind == "f" else np.zeros(size, dtype=v.dtype)
            view_of(out[key])[mask] = v

    run(lambda a: a[::S, ::S, ::S], np.ones([k // S + 1 for k in size], dtype=bool), S)
    s = S
    while s > 1:
        h = s // 2
        flags = [key for key, v in out.items() if v.dtype == bool and (keys is None or key in keys)]
        corner = np.asarray(sum(out[key][::s, ::s, ::s].astype(np.int64) << b for b, key in enumerate(flags)))
        c = [k - 1 for k in corner.shape]
        cells = corner[:-1, :-1, :-1]
        bad = np.zeros(c, dtype=bool)
        for dx in (0, 1):
            for dy in (0, 1):
                for dz in (0, 1):
                    bad |= corner[dx:dx + c[0], dy:dy + c[1], dz:dz + c[2]] != cells
        q = [np.arange(2 * k + 1) for k in c]
        lo = [np.clip((x - 1) // 2, 0, k - 1) for x, k in zip(q, c, strict=True)]
        hi = [np.clip(x // 2, 0, k - 1) for x, k in zip(q, c, strict=True)]
        touch = np.zeros([2 * k + 1 for k in c], dtype=bool)
        for ix in (lo[0], hi[0]):
            for iy in (lo[1], hi[1]):
                for iz in (lo[2], hi[2]):
                    touch |= bad[np.ix_(ix, iy, iz)]
        new = np.ones(touch.shape, dtype=bool)
        new[::2, ::2, ::2] = False
        fill = new & ~touch
        rep = np.ix_(*(x // 2 for x in q))     # a corner of every cell holding the node
        for v in out.values():
            view = v[::h, ::h, ::h]
            view[fill] = np.nan if v.dtype.kind == "f" else v[::s, ::s, ::s][rep][fill]

        def every(a: np.ndarray, h: int = h) -> np.ndarray:
            return a[::h, ::h, ::h]

        run(every, new & touch, h)
        s = h
    return {key: v[:n[0], :n[1], :n[2]].ravel() for key, v in out.items()}, count


def map_cases(rig: Rig, positions: np.ndarray, cases_rpy_deg: list[tuple[float, float, float]],
              frame_section: float | None = None, scene: CollisionScene | None = None,
              fcl_sample: int = 0, rng: np.random.Generator | None = None, threads: int = 1,
              chunk: int | None = None, *, euler: str = "rpy", floor: bool = False,
              conditions: Sequence[str] | None = None, evaluate: Sequence[str] = (),
              required_wrench: np.ndarray | None = None, refine_levels: int = 0,
              axes: Sequence[np.ndarray] | None = None) -> list[CaseMap]:
    """Check every grid position for each rotation case, and compare ``fcl_sample`` random grid poses
    per case with FCL. The cases run in a pool of ``threads`` (numpy releases the GIL) while the FCL
    reference (Python-bound) runs in the calling thread. The frame check is compared on every sampled
    pose (recomputed analytically there, not only where :func:`check_poses` needs it).

    ``euler``: the cases' angle convention (:func:`case_rotation`); ``floor``, ``conditions``, ``evaluate``,
    ``required_wrench``: as in :func:`check_poses`. ``refine_levels`` > 0: ``positions`` must be
    ``mesh_positions(axes)``; each case is computed by :func:`refine_grid` from every 2^levels-th node,
    refined where "feasible" changes (the other columns are exact only on the evaluated poses)."""
    rotations = [case_rotation(c, euler) for c in cases_rpy_deg]
    rng = rng if rng is not None else np.random.default_rng(0)
    n_fcl = min(fcl_sample, len(positions))
    samples = [np.sort(rng.choice(len(positions), n_fcl, replace=False)) for _ in rotations]

    def case(R: np.ndarray) -> tuple[dict[str, np.ndarray], int]:
        check = functools.partial(check_poses, rig, R=R, chunk=chunk, frame_section=frame_section, scene=scene,
                                  floor=floor, conditions=conditions, evaluate=evaluate,
                                  required_wrench=required_wrench)
        if refine_levels:
            assert axes is not None   # refine_levels needs the grid's axes
            return refine_grid(lambda p: check(p), axes, refine_levels, ("feasible",))
        return check(positions), len(positions)

    with ThreadPoolExecutor(max_workers=max(1, threads)) as pool:
        futures = [pool.submit(case, R) for R in rotations]
        refs = [fcl_reference(rig, positions[idx], R, frame_section) if n_fcl else {}
                for idx, R in zip(samples, rotations, strict=True)]
        results = [f.result() for f in futures]
    maps = []
    for c, R, idx, (verdicts, count), ref in zip(cases_rpy_deg, rotations, samples, results, refs, strict=True):
        p = positions[idx]
        differ: list[dict] = []
        stats: dict[str, dict[str, int]] = {}
        if n_fcl:
            if refine_levels or not set(contact_checks(rig)) <= set(verdicts):   # not evaluated there: check
                fast = check_poses(rig, p, R, chunk=chunk, conditions=contact_checks(rig))
            else:
                fast = {k: verdicts[k][idx] for k in contact_checks(rig)}
            fast = {k: fast[k] for k in contact_checks(rig)}
            if frame_section:
                fast["frame"] = frame_contact(rig, frame_section, p, R[None])
            margin = contact_margins(rig, p, R, frame_section)
            stats = agreement(fast, ref, margin)
            for k in ref:
                for n in np.nonzero(fast[k] != ref[k])[0][:20]:
                    differ.append({"check": k, "position_m": p[n].round(6).tolist(), "fast": bool(fast[k][n]),
                                   "fcl": bool(ref[k][n]), "margin_m": float(margin[k][n])})
        maps.append(CaseMap(tuple(float(a) for a in c), verdicts, stats, n_fcl, differ, euler, count))
    return maps
