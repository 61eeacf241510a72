"""Import a spatial single-link CASPR model (darwinlau/CASPR XML: ``<X>_cables.xml`` + ``<X>_bodies.xml``).

Supported, and nothing else (anything else is one :class:`RigError` line naming the file and element):

* bodies: one ``link_rigid`` whose ``joint`` is ``SPATIAL_EULER_XYZ``, q = [x, y, z, a, b, g] with the joint
  frame at p = q[:3] and R = Rx(a) Ry(b) Rz(g); ``physical`` gives ``mass``, ``com_location`` c (joint frame)
  and ``inertia`` (entries Ixx..Iyz of the tensor) about the CoM (``ref="com"``) or about the joint origin
  (``ref="joint"``, moved to the CoM by the parallel-axis theorem I_c = I_o − m(|c|² I₃ − c cᵀ));
  ``q_initial`` is the home pose; ``parent`` must be link 0 (the base), its ``location`` r_Parent (base frame) the
  joint's offset: CASPR puts the joint origin at r_Parent + q[:3] in the base frame (SystemModelBodies.update:
  r_OP = R_peᵀ (r_Parent + r_rel), r_rel = q[:3], for a link on the base), so the pipeline's pose position, a
  world position, is p = r_Parent + q[:3] and the home is r_Parent + q_initial[:3];
* cables: the ``cable_set`` with the given id, each a ``cable_ideal`` with ``properties/force_min|force_max``
  and exactly two ``attachment``s: link 0 the frame point a_i (world), link 1 the platform point, measured
  from the joint origin (``attachment_reference="joint"``) or from the CoM (``"com"``: b_i = c + location).

The pipeline's body frame is CASPR's joint frame (so ``Rig.com`` = c) and its pose angles are
rpy with R = Rz(yaw) Ry(pitch) Rx(roll): the home orientation is rpy_from_rotation(rotation_xyz(q[3:])).
The files' DTD is not needed (xml.etree does not read it).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.rig.geometry import Rig, RigError, limit_keys, make, tension_limits
from pipeline.rig.rotation import rotation_xyz, rpy_from_rotation

PROJECT_ROOT = Path(__file__).resolve().parents[2]
"""Relative ``rig.file`` paths resolve against the directory holding ``conf/``, not the cwd."""

JOINT_TYPE = "SPATIAL_EULER_XYZ"
CABLES_SUFFIX, BODIES_SUFFIX = "_cables.xml", "_bodies.xml"


@dataclass(frozen=True)
class CasprModel:
    """The numbers of one CASPR model, joint frame (SI units)."""

    name: str
    anchors: np.ndarray        # (m,3) a_i, world
    attachments: np.ndarray    # (m,3) b_i, joint frame
    force_min: np.ndarray      # (m,)
    force_max: np.ndarray      # (m,)
    mass: float
    com: np.ndarray            # (3,) c, joint frame
    inertia: np.ndarray        # (3,3) about the CoM, body axes
    q_initial: np.ndarray      # (6,) [x, y, z, a, b, g]
    r_parent: np.ndarray       # (3,) <parent><location>: the joint origin is at r_parent + q[:3] (world)
    body: str                  # the link's name (CASPR's active <link_rigid>; commented-out ones are not read)


def bodies_path(cables_file: Path) -> Path:
    """CASPR's naming: ``X_cables.xml`` -> ``X_bodies.xml`` in the same folder."""
    if not cables_file.name.endswith(CABLES_SUFFIX):
        raise RigError(f"rig.file: {cables_file}: a CASPR cables file must be named <robot>{CABLES_SUFFIX} "
                       f"(its bodies file is found beside it as <robot>{BODIES_SUFFIX}); point rig.file at it")
    return cables_file.with_name(cables_file.name[: -len(CABLES_SUFFIX)] + BODIES_SUFFIX)


def _parse(path: Path) -> ET.Element:
    if not path.is_file():
        raise RigError(f"rig.file: {path}: no such file; give the path of a CASPR <robot>{CABLES_SUFFIX} with "
                       f"its <robot>{BODIES_SUFFIX} beside it")
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as e:
        raise RigError(f"rig.file: {path}: malformed XML ({e}); fix the file or re-export it from CASPR") from None


def _one(parent: ET.Element, tag: str, path: Path, where: str) -> ET.Element:
    found = parent.findall(tag)
    if len(found) != 1:
        raise RigError(f"rig.file: {path}: <{where}> needs exactly one <{tag}>, found {len(found)}; add or "
                       "remove it")
    return found[0]


def _numbers(text: str | None, n: int, path: Path, where: str) -> np.ndarray:
    try:
        v = np.array([float(s) for s in (text or "").split()], dtype=float)
    except ValueError:
        v = np.empty(0)
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise RigError(f"rig.file: {path}: {where} must be {n} finite number(s), got {text!r}; fix the value")
    return v


def parse_bodies(path: Path) -> tuple[str, float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(name, mass, com c, inertia about the CoM, q_initial, r_Parent) of a one-link SPATIAL_EULER_XYZ bodies file."""
    root = _parse(path)
    links = root.find("links")
    if root.tag != "bodies_system" or links is None:
        raise RigError(f"rig.file: {path}: not a CASPR bodies file (expected <bodies_system><links>); "
                       f"give the {BODIES_SUFFIX} written by CASPR")
    kinds = [el.tag for el in links]
    if kinds != ["link_rigid"]:
        raise RigError(f"rig.file: {path}: <links> holds {kinds}; only one <link_rigid> (a single platform) "
                       "is supported — model the robot as one rigid link")
    link = links[0]
    joint = _one(link, "joint", path, "link_rigid")
    if joint.get("type") != JOINT_TYPE:
        raise RigError(f"rig.file: {path}: <joint type={joint.get('type')!r}> is not supported; only "
                       f"{JOINT_TYPE} (spatial 6-DOF, R = Rx Ry Rz) is")
    q0 = _numbers(joint.get("q_initial"), 6, path, "<joint q_initial>")
    phys = _one(link, "physical", path, "link_rigid")
    mass = float(_numbers(_one(phys, "mass", path, "physical").text, 1, path, "<mass>")[0])
    c = _numbers(_one(phys, "com_location", path, "physical").text, 3, path, "<com_location>")
    inertia = _one(phys, "inertia", path, "physical")
    e = {k: float(_numbers(_one(inertia, k, path, "inertia").text, 1, path, f"<inertia><{k}>")[0])
         for k in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")}
    tensor = np.array([[e["Ixx"], e["Ixy"], e["Ixz"]], [e["Ixy"], e["Iyy"], e["Iyz"]],
                       [e["Ixz"], e["Iyz"], e["Izz"]]])
    ref = inertia.get("ref")
    if ref == "joint":
        tensor = tensor - mass * (c @ c * np.eye(3) - np.outer(c, c))
    elif ref != "com":
        raise RigError(f"rig.file: {path}: <inertia ref={ref!r}> must be \"com\" or \"joint\"; set it")
    parent = _one(link, "parent", path, "link_rigid")
    num = (_one(parent, "num", path, "parent").text or "").strip()
    if num != "0":
        raise RigError(f"rig.file: {path}: <parent><num> is {num!r}; the single link must hang from the base (0)")
    r_parent = _numbers(_one(parent, "location", path, "parent").text, 3, path, "<parent><location>")
    return link.get("name") or path.stem, mass, c, tensor, q0, r_parent


def parse_cables(path: Path, cable_set: str | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                                              list[str]]:
    """(anchors, platform points as given, force_min, force_max, attachment_reference per cable) of one set."""
    root = _parse(path)
    if root.tag != "cables":
        raise RigError(f"rig.file: {path}: not a CASPR cables file (root <{root.tag}>, expected <cables>); "
                       f"give the {CABLES_SUFFIX} written by CASPR")
    sets = {s.get("id"): s for s in root.findall("cable_set")}
    wanted = cable_set if cable_set is not None else root.get("default_cable_set")
    if wanted not in sets:
        raise RigError(f"rig.cable_set: {path}: no <cable_set id={wanted!r}>; available: {sorted(map(str, sets))}")
    anchors, points, lo, hi, refs = [], [], [], [], []
    for k, cable in enumerate(sets[wanted]):
        where = f"<cable_set id={wanted!r}> cable {k} ({cable.get('name')!r})"
        if cable.tag != "cable_ideal":
            raise RigError(f"rig.file: {path}: {where} is a <{cable.tag}>; only <cable_ideal> cables are "
                           "supported (no pulleys, springs or other cable models) — choose another cable_set")
        ref = cable.get("attachment_reference")
        if ref not in ("joint", "com"):
            raise RigError(f"rig.file: {path}: {where}: attachment_reference={ref!r} must be \"joint\" or \"com\"")
        props = _one(cable, "properties", path, "cable_ideal")
        lo.append(_numbers(_one(props, "force_min", path, "properties").text, 1, path, f"{where} <force_min>")[0])
        hi.append(_numbers(_one(props, "force_max", path, "properties").text, 1, path, f"{where} <force_max>")[0])
        att = _one(cable, "attachments", path, "cable_ideal")
        other = [el.tag for el in att if el.tag != "attachment"]
        if other:
            raise RigError(f"rig.file: {path}: {where}: <{other[0]}> is not supported (pulleys are not modelled); "
                           "use a cable_set whose cables have two plain <attachment>s")
        by_link: dict[str, list[ET.Element]] = {}
        for a in att:
            by_link.setdefault((_one(a, "link", path, "attachment").text or "").strip(), []).append(a)
        if sorted(by_link) != ["0", "1"] or any(len(v) != 1 for v in by_link.values()):
            raise RigError(f"rig.file: {path}: {where}: <attachments> must be one <attachment> on link 0 (frame) "
                           f"and one on link 1 (platform), got links {[a.findtext('link') for a in att]}")
        anchors.append(_numbers(_one(by_link["0"][0], "location", path, "attachment").text, 3, path,
                                f"{where} link 0 <location>"))
        points.append(_numbers(_one(by_link["1"][0], "location", path, "attachment").text, 3, path,
                               f"{where} link 1 <location>"))
        refs.append(ref)
    if not anchors:
        raise RigError(f"rig.file: {path}: <cable_set id={wanted!r}> has no cables; add <cable_ideal>s")
    return np.array(anchors), np.array(points), np.array(lo), np.array(hi), refs


def load_caspr(cables_file: str | Path, cable_set: str | None = None) -> CasprModel:
    """Read a CASPR model (``cable_set`` None: the file's ``default_cable_set``)."""
    cables_file = Path(cables_file)
    anchors, points, lo, hi, refs = parse_cables(cables_file, cable_set)
    name, mass, c, inertia, q0, r_parent = parse_bodies(bodies_path(cables_file))
    b = points + np.where(np.array(refs)[:, None] == "com", c, 0.0)
    return CasprModel(name=name, anchors=anchors, attachments=b, force_min=lo, force_max=hi, mass=mass, com=c,
                      inertia=inertia, q_initial=q0, r_parent=r_parent, body=name)


def resolve(file: str | Path) -> Path:
    """A ``rig.file`` path: absolute as given, relative against the project root."""
    path = Path(file)
    return path if path.is_absolute() else PROJECT_ROOT / path


def caspr_rig_from_dict(cfg: Mapping[str, Any]) -> Rig:
    """The Rig of a ``family: caspr`` config: ``file``, ``cable_set``, ``cable.{diameter, youngs_modulus_pa}``,
    ``tension.{min,max}`` (override the XML limits when not null), ``frame.{bounds, floor_z}``, ``platform.box``
    (full edge lengths of a box hull about the joint origin), ``home.{position, rpy_deg}`` (override q_initial;
    a world position, like every pose position: r_Parent + q[:3]). ``Rig.params["body"]`` names the link read."""
    if not cfg.get("file"):
        raise RigError("rig.file: not set; give the path of a CASPR <robot>_cables.xml, e.g. "
                       "rig.file=data/caspr/IPAnema_2/IPAnema_2_cables.xml")
    model = load_caspr(resolve(cfg["file"]), cfg.get("cable_set"))
    limits = tension_limits(cfg, {"tension_min": model.force_min, "tension_max": model.force_max})
    frame, platform, home = cfg.get("frame") or {}, cfg.get("platform") or {}, cfg.get("home") or {}
    box = platform.get("box")
    rpy = (np.deg2rad(home["rpy_deg"]) if home.get("rpy_deg") is not None
           else rpy_from_rotation(rotation_xyz(model.q_initial[3:]))[0])
    keys = tuple(k if k.startswith("tension.") else f"file ({cfg['file']}) <{k.replace('cables.tension', 'force')}>"
                 for k in limit_keys(cfg))
    return make(cfg.get("name") or model.name, model.anchors, model.attachments, **limits, limit_keys=keys,
                geometry_key=f"file ({cfg['file']})", params={"body": model.body},
                mass=model.mass,
                inertia=model.inertia, com=model.com, cable_diameter=cfg["cable"]["diameter"],
                youngs_modulus=cfg["cable"]["youngs_modulus_pa"], gravity=cfg["gravity"],
                home=home["position"] if home.get("position") is not None else model.r_parent + model.q_initial[:3],
                home_rpy=rpy,
                bounds=frame.get("bounds"), floor_z=frame.get("floor_z"),
                platform_box=None if box is None else np.asarray(box, dtype=float) / 2.0)
