"""What each config key means, written down independently of the validators, so the fuzz test can fail.

Every leaf of every group's ``Schema`` (and every option's composed tree) must have a rule here:
``test_every_key_has_a_declared_meaning`` fails, listing the keys, when a group gains keys nobody has
described. Rules are short strings:

    num | int | str | bool | pair | listN | rowsN | any    the kind (pair = list2: a list of two numbers;
                                           rowsN: a list of lists of N numbers)
    ?kind                                  null is allowed as well
    >x  >=x  <x  <=x  !=x                  bounds (on each item, for a pair)
    nonempty, choice=a|b                   strings
    ordered, int, distinct                 lists: low <= high; integer items; no repeats
    nonempty                               also: rows, at least one

Relations between keys are ``Cross`` (checkable here: the keys, the key the error may name, the test) or
``Coupled`` (physics we do not re-derive here: any of ``named`` may be reported when one of ``keys`` is
invalid). ``WHEN`` limits rules to the options that use them (e.g. ``trajectory.ship.*`` when kind = ship).
Sources: the group's schema module and option files, cited per group.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

from pipeline.control.config import KINDS as CONTROLLER_KINDS
from pipeline.control.config import PLUGINS
from pipeline.engine.keys import walk

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")


@dataclass(frozen=True)
class Rule:
    kind: str  # num | int | str | bool | list (of ``length`` numbers) | any
    length: int = 0
    optional: bool = False
    bounds: tuple[tuple[str, float], ...] = ()
    choices: tuple[str, ...] = ()
    nonempty: bool = False
    ordered: bool = False
    int_items: bool = False
    distinct: bool = False


def rule(text: str) -> Rule:
    head, *tokens = text.split()
    optional = head.startswith("?")
    kind = head.lstrip("?")
    bounds, choices, nonempty, ordered, int_items, distinct = [], (), False, False, False, False
    for tok in tokens:
        if tok == "nonempty":
            nonempty = True
        elif tok == "ordered":
            ordered = True
        elif tok == "int":
            int_items = True
        elif tok == "distinct":
            distinct = True
        elif tok.startswith("choice="):
            choices = tuple(tok.removeprefix("choice=").split("|"))
        else:
            op = next(o for o in (">=", "<=", "!=", ">", "<") if tok.startswith(o))
            bounds.append((op, float(tok[len(op):])))
    length = 2 if kind == "pair" else int(kind[4:]) if kind[:4] in ("list", "rows") else 0
    kind = ("rows" if kind.startswith("rows") else "list") if length else kind
    assert kind in ("num", "int", "str", "bool", "list", "rows", "any"), text
    return Rule(kind, length, optional, tuple(bounds), choices, nonempty, ordered, int_items, distinct)


_OPS: dict[str, Callable[[float, float], bool]] = {
    ">": lambda v, x: v > x, ">=": lambda v, x: v >= x, "<": lambda v, x: v < x, "<=": lambda v, x: v <= x,
    "!=": lambda v, x: v != x}


def _number(v: Any, integer: bool = False) -> bool:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    return isinstance(v, int) if integer else math.isfinite(v)


def satisfied(r: Rule, v: Any) -> bool:
    """Whether value ``v`` means something under rule ``r``."""
    if r.kind == "any":
        return True
    if v is None:
        return r.optional
    if r.kind == "bool":
        return isinstance(v, bool)
    if r.kind == "str":
        return isinstance(v, str) and (not r.nonempty or v != "") and (not r.choices or v in r.choices)
    if r.kind == "rows":
        return (isinstance(v, list) and (len(v) > 0 or not r.nonempty)
                and all(isinstance(row, list) and len(row) == r.length and all(_number(x) for x in row) for row in v))
    if r.kind == "list":
        if not (isinstance(v, list) and len(v) == r.length and all(_number(x, r.int_items) for x in v)):
            return False
        if r.distinct and len(set(v)) < len(v):
            return False
        return all(_OPS[op](x, b) for x in v for op, b in r.bounds) and (not r.ordered or v[0] <= v[1])
    if not _number(v, r.kind == "int"):
        return False
    return all(_OPS[op](v, b) for op, b in r.bounds)


@dataclass(frozen=True)
class Cross:
    """A relation between keys of one group; ``holds(g)`` on the group's plain dict."""

    keys: tuple[str, ...]
    holds: Callable[[dict[str, Any]], bool]


@dataclass(frozen=True)
class Coupled:
    """A relation checked by physics we do not re-derive: when one of ``keys`` is changed, any of ``named`` may
    be the key reported, and we only draw values that break a key's own rule."""

    keys: tuple[str, ...]
    named: tuple[str, ...]


@dataclass
class Meaning:
    rules: dict[str, str]
    cross: list[Cross] = field(default_factory=list)
    coupled: list[Coupled] = field(default_factory=list)
    when: list[tuple[str, Callable[[dict[str, Any]], bool]]] = field(default_factory=list)
    delegated: dict[str, str] = field(default_factory=dict)
    """prefix -> group whose rules apply below it (e.g. camera.ship is a trajectory preset)."""


def get(g: dict[str, Any], dotted: str) -> Any:
    return walk(g, dotted)


# --- rig: pipeline/rig/config.py, conf/rig/d0.yaml (sizes in m, mass in kg, tensions in N) ---------------
MIN_CLEARANCE = 0.1  # the platform's diagonal must leave 10 % of the frame edge free (rig schema docstring)
_CUBE = lambda g: g["family"] == "cube"  # noqa: E731
_GENERAL = lambda g: g["family"] != "cube"  # noqa: E731
RIG = Meaning(
    rules={"name": "str nonempty", "family": "str choice=cube|explicit|caspr", "file": "?str nonempty",
           "cable_set": "?str nonempty", "frame": "any", "frame.size": "num >0", "frame.bounds": "?rows2 nonempty",
           "frame.floor_z": "?num", "platform": "any",
           "platform.width": "num >0", "platform.height": "num >0", "platform.attach_offset": "num >=0",
           "platform.mass": "num >0", "platform.com": "?list3", "platform.inertia": "rows3 nonempty",
           "platform.box": "?list3 >0", "cable": "any", "cable.diameter": "num >0",
           # the parts (free-form dicts, checked by pipeline/rig/parts.py: tests/rig/test_parts.py)
           "platform.mass_model": "?str choice=fixed|parts", "platform.deck": "any", "platform.hardware": "any",
           "platform.parts": "any",
           "cable.youngs_modulus_pa": "num >0", "gravity": "num >0", "tension": "any", "tension.min": "?num >=0",
           "tension.max": "?num >0",
           "cables": "any", "cables.anchors": "rows3 nonempty", "cables.attachments": "rows3 nonempty",
           "cables.tension_min": "any", "cables.tension_max": "any", "cables.groups": "any",
           "home": "any", "home.position": "?list3", "home.rpy_deg": "?list3"},
    cross=[
        Cross(("tension.min", "tension.max"), lambda g: None in (g["tension"]["min"], g["tension"]["max"])
              or g["tension"]["min"] < g["tension"]["max"]),
        Cross(("platform.width", "frame.size"), lambda g: not _CUBE(g) or g["platform"]["width"] < g["frame"]["size"]),
        Cross(("platform.height", "frame.size"),
              lambda g: not _CUBE(g) or g["platform"]["height"] < g["frame"]["size"]),
        Cross(("platform.width", "platform.height", "frame.size"),
              lambda g: not _CUBE(g) or math.hypot(math.sqrt(2) * g["platform"]["width"], g["platform"]["height"])
              <= (1 - MIN_CLEARANCE) * g["frame"]["size"]),
        Cross(("platform.attach_offset", "platform.width"),
              lambda g: not _CUBE(g) or g["platform"]["attach_offset"] <= g["platform"]["width"] / 2),
        Cross(("cable.diameter", "platform.width"),
              lambda g: not _CUBE(g) or g["cable"]["diameter"] < g["platform"]["width"]),
        Cross(("frame.bounds",), lambda g: _CUBE(g) or g["frame"]["bounds"] is None
              or (len(g["frame"]["bounds"]) == 3 and all(lo < hi for lo, hi in g["frame"]["bounds"]))),
    ],
    coupled=[Coupled(("tension.min", "tension.max"), ("tension.min", "tension.max")),
             # the cube's w, h, c can make J rank-deficient at home (e.g. c = 0): the rig check names rig.platform
             Coupled(("platform.attach_offset", "platform.width", "platform.height", "frame.size"), ("platform",)),
             Coupled(("frame.bounds", "home.position", "home.rpy_deg", "platform.com", "platform.box",
                      "cables.anchors", "cables.attachments", "platform.inertia", "file", "cable_set"),
                     ("frame.bounds", "home.position", "home.rpy_deg", "platform.com", "platform.box",
                      "cables.anchors", "cables.attachments", "platform.inertia", "file", "cable_set",
                      "platform.mass"))],
    when=[("frame.size", _CUBE), ("platform.width", _CUBE), ("platform.height", _CUBE),
          ("platform.attach_offset", _CUBE), ("platform.mass", lambda g: g["family"] != "caspr"),
          ("platform.com", lambda g: g["family"] == "explicit"), ("platform.inertia", lambda g: g["family"] == "explicit"),
          ("cables.", lambda g: g["family"] == "explicit"), ("frame.bounds", _GENERAL), ("frame.floor_z", _GENERAL),
          ("platform.box", _GENERAL), ("home.", _GENERAL), ("file", lambda g: g["family"] == "caspr"),
          ("cable_set", lambda g: g["family"] == "caspr")])

# --- calibration: pipeline/schemas/calibration.py, conf/calibration/default.yaml ---------------------------
CALIBRATION = Meaning(rules={"data": "str nonempty", "outlier_z": "num >0", "gravity": "num >0"})

# --- report: pipeline/schemas/report.py, conf/report/default.yaml ----------------------------------------
REPORT = Meaning(rules={"dir": "str nonempty", "embed_figures": "bool", "metrics_max_rows": "int >=1"})

# --- bound: pipeline/control/bound_config.py, conf/bound/default.yaml ------------------------------------
BOUND = Meaning(rules={"pad_s": "num >=0", "substeps": "int >=1", "jit": "bool", "jit_opt_level": "int >=0 <=3",
                       "max_iter": "int >=1", "tol": "num >0", "mu_strategy": "str choice=adaptive|monotone",
                       "processes": "int >=1",
                       "max_intervals": "int >=1",
                       "minimax_iterations": "int >=0", "yardstick_file": "str nonempty",
                       "yardstick_trajectory": "str choice=periodic|perry_ss6_paper"})

# --- landing: pipeline/control/landing.py (mass 0 = no landing) --------------------------------------------
_CONTROLLER_KEYS = {  # kinds -> the keys only they read (an option of another kind leaves them ``???``)
    "es_clf_qp clf_qp_paper": "penalty",
    "clf_qp_paper": "decay_rate",
    "es_clf_qp": "q_pos q_vel r_input epsilon tracking_weights",
    "es_clf_qp mpc": "margin_weight disturbance_observer observer_bandwidth_rad_s observer_rotations "
                     "observer_mass",
    "pd_tension_distribution": "kp kd",
    "mpc": "horizon_s node_dt_s tension_rate_max rate_weight velocity_weight terminal_weight prestabilise_weight "
           "drop_late_solves yardstick_file yardstick_trajectory"}


def _periods(r: float) -> int:
    """``r`` rounded when it is a whole number (to 1e-6, as the schema checks), else 0."""
    return round(r) if abs(r - round(r)) < 1e-6 else 0


LANDING = Meaning(rules={"name": "str", "mass_kg": "num >=0", "time_s": "num >=0", "announced": "bool",
                         "payload": "str choice=point_mass|rigid", "drone": "any", "drone.inertia_kgm2": "any",
                         "drone.com_height_m": "num >0", "drone.feet_m": "any", "drone.deck_margin_m": "num >=0",
                         # the drone-landing experiment (stage landing, pipeline/landing/)
                         "policies": "any", "landings": "int >=1", "seed": "int >=0", "plant": "str choice=ideal|twin",
                         "twin_update_hz": "num >0",   # plant twin: it must divide sensors.loop_hz (across groups)
                         "estimator": "str choice=paper|fitEllipse|fitEllipseDirect|ippe|sqpnp", "after_s": "num >0",
                         "pnp": "str choice=ippe|sqpnp|none",
                         "processes": "int >=1", "hover": "any", "hover.start_s": "num >=0",
                         "hover.max_wait_s": "num >0", "hover.altitude_m": "num >0", "hover.noise_m": "num >=0",
                         "hover.noise_time_s": "num >0", "hover.known_position_std_m": "num >0",
                         "hover.known_velocity_std_m_s": "num >0", "markers": "any", "markers.circle_diameter_m": "num >0",
                         "markers.marker_diameter_m": "num >0", "descent": "any", "descent.time_s": "num >0",
                         "descent.flare_m": "num >0", "descent.touchdown_speed_m_s": "num >0", "gear": "any",
                         "gear.stiffness_n_m": "num >0", "gear.damping_n_s_m": "num >0", "full_scale": "any",
                         "full_scale.roll_deg": "num >0", "full_scale.pitch_deg": "num >0",
                         "full_scale.vz_m_s": "num >0", "full_scale.lateral_m": "num >0", "forecast": "any",
                         "forecast.model": "str choice=auto|ar|spectral", "forecast.order": "int >=1",
                         "forecast.measurement_std_deg": "num >0", "forecast.level": "num >=0 <=1",
                         "forecast.samples": "int >=1",
                         "forecast.ar_min_frames": "int >=1", "forecast.compare_seas": "int >=1",
                         "forecast.spectral_seed": "int >=0",
                         "forecast.calibration_seed": "int >=0", "forecast.calibration_seas": "int >=0", "output": "any", "output.mcap_frames": "int >=0",
                         "output.mcap_rate_hz": "num >0"})

# --- plant: pipeline/control/plant_config.py, conf/plant/*.yaml (compare.<name>: controller configs) ---------
PLANT = Meaning(rules={"name": "str", "kind": "str choice=ideal|twin", "compare": "any", "update_hz": "any",
                       "state_source": "str choice=encoder|mocap|truth", "preview": "bool", "step_amplitude_n": "num >0",
                       "mocap": "any", "mocap.rate_hz": "num >0", "mocap.latency_s": "num >=0",
                       "mocap.position_sigma_m": "num >=0", "mocap.rotation_sigma_rad": "num >=0",
                       "mocap.velocity_frames": "int >=2", "mocap.seed": "int >=0", "loadcell_gains": "any",
                       "step_duration_s": "num >=2", "yardstick_file": "str",
                       "yardstick_trajectory": "str choice=periodic|perry_ss6_paper"},
                delegated={f"compare.{k}": "controller" for k in CONTROLLER_KINDS})

# --- controller: pipeline/control/config.py, conf/controller/*.yaml ---------------------------------------
CONTROLLER = Meaning(
    rules={"name": "str", "kind": f"str choice={'|'.join(CONTROLLER_KINDS)}", "rate_hz": "num >0",
           "plant_dt_s": "num >0", "solver": f"str choice={'|'.join(PLUGINS)}", "penalty": "num >0",
           "decay_rate": "num >0", "q_pos": "num >0", "q_vel": "num >0", "r_input": "num >0", "epsilon": "num >0",
           "margin_weight": "num >=0", "disturbance_observer": "bool", "observer_bandwidth_rad_s": "num >0",
           "tracking_weights": "list6 >0", "observer_rotations": "bool", "observer_mass": "bool",
           "kp": "num >0", "kd": "num >0",
           "horizon_s": "num >0", "node_dt_s": "num >0", "tension_rate_max": "num >0", "rate_weight": "num >0",
           "velocity_weight": "num >=0", "terminal_weight": "num >=0", "drop_late_solves": "bool",
           "prestabilise_weight": "num >0",
           "yardstick_file": "str", "yardstick_trajectory": "str choice=periodic|perry_ss6_paper"},
    when=[(k, lambda g, kinds=kinds: g["kind"] in kinds.split()) for kinds, keys in _CONTROLLER_KEYS.items()
          for k in keys.split()],
    cross=[Cross(("rate_hz", "plant_dt_s"),  # the controller period is a whole number (>= 1) of plant steps
                 lambda g: (r := 1 / (g["rate_hz"] * g["plant_dt_s"])) >= 0.5 and round(r) >= 1
                 and abs(r - round(r)) < 1e-9),
           Cross(("node_dt_s", "rate_hz"),  # mpc: nodes a whole number of periods
                 lambda g: g["kind"] != "mpc" or _periods(g["node_dt_s"] * g["rate_hz"]) >= 1),
           Cross(("horizon_s", "rate_hz"),  # mpc: a horizon of at least two periods, a whole number of them
                 lambda g: g["kind"] != "mpc" or _periods(g["horizon_s"] * g["rate_hz"]) >= 2)])

# --- trajectory: pipeline/motion/config.py, pipeline/motion/params.py docstring, conf/trajectory/*.yaml --
_TRAJECTORY_RULES = {
    "name": "str", "kind": "str choice=periodic|ship|ship_bem", "seed": "int >=0", "duration_s": "num >0",
    "rest_s": "num >=0", "dt_s": "num >0", "ramp_s": "num >=0", "periodic": "any", "ship": "any",
    **{f"periodic.{d}": "any" for d in DOFS},
    **{f"periodic.{d}.range_{'m' if d in DOFS[:3] else 'deg'}": "pair ordered" for d in DOFS},
    **{f"periodic.{d}.period_s": "num >0" for d in DOFS},
    **{f"periodic.{d}.phase_deg": "num" for d in DOFS},
    "ship.vessel": "any", "ship.vessel.length_m": "num >0", "ship.vessel.beam_m": "num >0",
    "ship.vessel.draft_m": "num >0", "ship.vessel.speed_mps": "num >=0",
    "ship.sea": "any", "ship.sea.spectrum": "str choice=bretschneider|jonswap", "ship.sea.hs_m": "num >0",
    "ship.sea.modal_period_s": "num >0", "ship.sea.gamma": "num >=1", "ship.sea.heading_deg": "num >=0 <360",
    "ship.sea.spreading_s": "?num >0", "ship.rao": "any",
    **{f"ship.rao.{d}": "any" for d in DOFS},
    **{f"ship.rao.{d}.natural_period_s": "?num >0" for d in DOFS},
    **{f"ship.rao.{d}.damping": "num >0" for d in DOFS},
    "ship.components": "int >=1", "ship.jitter": "bool", "ship.translation_scale": "num >0",
    "ship.rotation_scale": "num >0", "ship.target_range": "any",
    **{f"ship.target_range.{k}": "num >0"
       for k in ("surge_m", "sway_m", "heave_m", "roll_deg", "pitch_deg", "yaw_deg")},
}
TRAJECTORY = Meaning(
    rules={**_TRAJECTORY_RULES, "scale": "num >0"},
    cross=[Cross(("ramp_s", "duration_s"), lambda g: 2 * g["ramp_s"] <= g["duration_s"]),  # fade in + out fit
           Cross(("dt_s", "duration_s"), lambda g: g["dt_s"] <= g["duration_s"])],
    when=[("periodic.", lambda g: g["kind"] == "periodic"), ("ship.", lambda g: g["kind"] in ("ship", "ship_bem")),
          ("ship.target_range.", lambda g: g["ship"]["target_range"] is not None)])

# --- camera: pipeline/vision/config.py, conf/camera/pi_v2.yaml (grey levels in DN, 0..255) -----------------
RING_SPACING = math.sin(math.pi / 8)  # chord between neighbouring ring markers per unit circle diameter
CAMERA = Meaning(
    rules={
        "name": "str", "altitude_m": "num >0", "circle_diameter_m": "num >0", "marker_diameter_m": "num >0",
        "bow_scale": "num >1.2", "hover_offset_m": "num >=0", "noise_std": "num >=0",
        "resolution": "pair int >0", "focal_angles_deg": "pair >0 <180",
        "look": "any", "look.background": "num >=0 <=255", "look.foreground": "num >=0 <=255",
        "look.blur_sigma_px": "num >=0", "look.exposure": "num >0",
        "detector": "str choice=contours|blob", "downscale": "int >=1", "refine_centroids": "bool",
        "small_tilt_deg": "num >0", "fallback": "str choice=none|sqpnp|ippe", "seed": "int >=0",
        "detector_compare_frames": "int >=1",
        "case1": "any", "case1.frames": "int >=1", "case1.roll_deg": "pair", "case1.pitch_deg": "pair",
        "case1.yaw_deg": "pair", "case2": "any", "case2.frame_rate_hz": "num >0", "case2.max_frames": "int >=0",
        "offset": "any", "offset.frames": "int >=1", "offset.seed": "int >=0",
        "hardware": "any", "hardware.altitude_m": "num >0", "hardware.circle_diameter_m": "num >0",
        "hardware.marker_diameter_m": "num >0", "hardware.roll_deg": "num", "hardware.pitch_deg": "num",
        "hardware.yaw_deg": "num", "hardware.frames": "int >=1", "hardware.frame_rate_hz": "num >0",
        "hardware.noise_std": "num >=0", "hardware.blur_sigma_px": "num >=0", "hardware.exposure": "num >0",
        "hardware.seed": "int >=0", "landing": "any", "landing.threshold_deg": "num >0",
        "landing.min_duration_s": "num >=0", "output": "any", "output.mcap_frames": "int >=0",
        "output.mcap_scale": "num >=0.01 <=1", "output.jpeg_quality": "int >=0 <=100",  # OpenCV JPEG quality
        "ship": "any",
    },
    cross=[
        Cross(("look.foreground", "look.background"),
              lambda g: g["look"]["foreground"] > g["look"]["background"] + 20),
        Cross(("marker_diameter_m", "bow_scale", "circle_diameter_m"),
              lambda g: g["marker_diameter_m"] * g["bow_scale"] < g["circle_diameter_m"] * RING_SPACING),
        Cross(("hardware.marker_diameter_m", "bow_scale", "hardware.circle_diameter_m"),
              lambda g: g["hardware"]["marker_diameter_m"] * g["bow_scale"]
              < g["hardware"]["circle_diameter_m"] * RING_SPACING),
    ],
    delegated={"ship": "trajectory"})

# --- s4: pipeline/schemas/s4.py, conf/s4/model_s4.yaml (Table 6.2, 6.4) -----------------------------------
_S4_LENGTHS = ("drive_wheel_radius_m", "control_wheel_radius_m", "arm_length_m", "body_length_m",
               "sea_offset_x_m", "sea_offset_z_m", "d1_m", "d2_m", "d3_m", "d4_m")
S4 = Meaning(
    rules={
        "mass": "num >0", "paper_mass": "num >0", "gravity": "num >0", "geometry": "any",
        **{f"geometry.{k}": "num >0" for k in _S4_LENGTHS},
        "geometry.arm_angle_deg": "?num >=-89 <=89", "geometry.control_wheel_angle_deg": "num >0 <=90",
        "pipe": "any", "pipe.diameter_m": "num >0", "pipe.contact_tolerance_m": "num >=0",
        "sweep": "any", "sweep.theta_max_deg": "num >0 <=90", "sweep.phi_max_deg": "num >0 <=180",
        "sweep.step_deg": "num >0", "sweep.mcap_step_deg": "num >0", "sweep.pinocchio_step_deg": "num >0",
        "friction_mu": "any",   # one coefficient or [low, high], each in (0, 2] (Cross below)
        "spring": "any", **{f"spring.{k}": "num >0" for k in ("youngs_modulus_pa", "wire_diameter_m",
                                                             "mean_diameter_m", "coils", "leg_length_m",
                                                             "paper_rate_Nm_per_rad")},
        "sea": "any", "sea.rate": "str choice=paper|formula", "sea.stall_torque_Nm": "num >0",
        "sea.deflection_max_deg": "num >0 <=180", "sea.fit_range_deg": "num >0",
        **{f"sea.{r}": "any" for r in ("type_a", "type_b")},
        **{f"sea.{r}.arm_length_m": "num >0" for r in ("type_a", "type_b")},
        **{f"sea.{r}.initial_arm_angle_deg": "num >=-89 <=89" for r in ("type_a", "type_b")},
        **{f"sea.{r}.paper_rmse_Nm": "num >=0" for r in ("type_a", "type_b")},
        "sea.force_sensor": "any", "sea.force_sensor.a": "num !=0", "sea.force_sensor.b": "num",
        "sea.force_sensor.rmse_kg": "num >0",
        "motors": "any", **{f"motors.{k}": "num >0" for k in ("drive_rated_mNm", "control_rated_mNm",
                                                             "servo_max_mNm", "spring_max_mNm")},
        "distribution": "any", **{f"distribution.{k}": "num >=0" for k in ("arm_frac", "drive_frac", "control_frac")},
        "distribution.body_width_m": "num >0", "distribution.body_height_m": "num >0",
    },
    cross=[
        Cross(("friction_mu",), lambda g: isinstance(g["friction_mu"], list) and len(g["friction_mu"]) in (1, 2)
              and all(_number(v) and 0 < v <= 2 for v in g["friction_mu"])
              and g["friction_mu"][0] <= g["friction_mu"][-1]),
        Cross(("sea.fit_range_deg", "sea.deflection_max_deg"),
              lambda g: g["sea"]["fit_range_deg"] <= g["sea"]["deflection_max_deg"]),
        Cross(("distribution.arm_frac", "distribution.drive_frac", "distribution.control_frac"),  # body mass left
              lambda g: 2 * sum(g["distribution"][k] for k in ("arm_frac", "drive_frac", "control_frac")) < 1),
    ],
    coupled=[Coupled(tuple(f"geometry.{k}" for k in (*_S4_LENGTHS, "arm_angle_deg", "control_wheel_angle_deg"))
                     + ("pipe.diameter_m", "pipe.contact_tolerance_m", "mass", "gravity"),
                     ("pipe.diameter_m", "geometry.arm_length_m", "geometry.arm_angle_deg"))])

# --- workspace: pipeline/schemas/workspace.py, conf/workspace/default.yaml (Table 3.1 cases in degrees) -------
WORKSPACE = Meaning(
    rules={"grid_step_m": "num >0", "grid": "str choice=cells|nodes", "cases": "rows3 nonempty",
           # bounds_m: per axis [low, high] with low < high (m); null = the rig's frame box
           "bounds_m": "?rows2", "axis_steps_m": "?list3 >0", "max_poses": "int >=1", "euler": "str choice=rpy|xyz",
           # conditions/columns: names from pipeline.rig.conditions.CONDITIONS / COLUMNS; floor needs a rig floor
           "conditions": "any", "columns": "any", "floor": "bool", "required_wrench": "list6 >=0",
           "drone_on_deck": "bool", "refine": "bool", "refine_levels": "int >=1",
           "fcl_sample": "int >=0", "seed": "int >=0", "frame_member_m": "num >=0", "meshes": "any",
           "trends_grid_step_m": "num >=0", "threads": "int >=1", "chunk": "int >=1", "mcap_points_max": "int >=0",
           "figure_points_max": "int >=0"},
    cross=[Cross(("bounds_m",), lambda g: g["bounds_m"] is None
                 or (len(g["bounds_m"]) == 3 and all(lo < hi for lo, hi in g["bounds_m"])))])


# --- sensors: pipeline/sensing/config.py, conf/sensors/hardware.yaml (rates in Hz, probabilities in [0, 1)) ---
def _divides(rate: float, loop: float) -> bool:
    ratio = loop / rate
    return abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1


_MOTOR = ("stall_torque_nm", "no_load_speed_rpm", "stall_current_a", "supply_voltage_v", "gear_ratio", "encoder_cpr",
          "rotor_inertia_kgm2", "roller_radius_m")
SENSORS = Meaning(
    rules={
        "name": "str nonempty", "update_hz": "num >0", "feedback": "str choice=loadcell|fused",
        "desired_source": "str choice=model|twin", "feedforward": "str choice=kinematic|none", "loop_hz": "num >0",
        "sim_dt_s": "num >0", "motion_scale": "any", "motion_scale.translation": "num >0", "motion_scale.rotation": "num >0", "seed": "int", "nis_seeds": "any", "ablation": "bool", "regimes": "any",
        "motor": "any", **{f"motor.{k}": "num >0" for k in _MOTOR}, "motor.deadband_v": "num >=0",
        "motor.supply_resistance_ohm": "num >=0", "cable.friction_n": "num >=0", "cable.friction_coef": "num >=0",
        "cable.friction_speed_m_per_s": "num >0", "hardware_seeds": "any", "uncertain": "any", "identify": "any",
        **{f"identify.{k}": "int >=1" for k in ("n_trials", "batch", "startup_trials")}, "identify.seeds": "any",
        "identify.sampler_seed": "int", "identify.sensitivity_step": "num >0",
        "cable": "any", **{f"cable.{k}": "num >=0" for k in ("series_compliance_m_per_n", "damping_n_s_per_m",
                                                             "homing_error_m", "stiffness_error")},
        "loadcell": "any", "loadcell.rate_hz": "num >0", "loadcell.latency_s": "num >=0 <1",
        "loadcell.noise_sigma": "list8 >0", "loadcell.noise_unit": "str choice=kgf|N",
        "loadcell.sensor_ids": "list8 int distinct", "loadcell.fit": "str choice=plain|robust",
        "loadcell.lowpass_hz": "num >0",
        "pid": "any", "pid.mode": "str choice=simc|fixed", "pid.tau_c_factor": "num >0", "pid.kp": "num >=0",
        "pid.ki": "num >=0", "pid.kd": "num >=0", "pid.derivative_filter_s": "num >0", "pid.limit_v": "num >0",
        "pid.reset_on_update": "bool", "pid.derivative_time_factor": "num >=0",
        "fusion": "any", "fusion.filter": "str choice=per_cable|joint", "fusion.process_voltage_v": "num >0",
        "fusion.offset_walk_n_per_sqrt_s": "num >0", "fusion.encoder_model_std_n": "num >0",
        "fusion.dynamic_tension_std_n": "num >0", "fusion.dynamic_tension_time_s": "num >0",
        "fusion.command_accel_share": "num >=0",
        "fusion.complementary_hz": "num >0",
        "dropouts": "any", **{f"dropouts.{k}": "num >=0 <1" for k in ("packet_loss", "nan_prob", "encoder_loss")},
        "dropouts.outage_start_s": "num >=0", "dropouts.outage_s": "num >=0",
    },
    coupled=[Coupled(("loadcell.sensor_ids", "loadcell.noise_sigma"),
                     ("loadcell.sensor_ids", "loadcell.noise_sigma"))],
    cross=[
        Cross(("update_hz", "loop_hz"), lambda g: _divides(g["update_hz"], g["loop_hz"])),
        Cross(("loadcell.rate_hz", "loop_hz"), lambda g: _divides(g["loadcell"]["rate_hz"], g["loop_hz"])),
        Cross(("loop_hz",), lambda g: _divides(10.0, g["loop_hz"])),  # the seed's 1 Hz and 10 Hz tests must run
        Cross(("nis_seeds",), lambda g: isinstance(g["nis_seeds"], list) and len(g["nis_seeds"]) > 0
              and all(_number(v, True) for v in g["nis_seeds"]) and len(set(g["nis_seeds"])) == len(g["nis_seeds"])),
        Cross(("identify.seeds",), lambda g: isinstance(g["identify"]["seeds"], list) and len(g["identify"]["seeds"]) >= 3
              and all(_number(v, True) for v in g["identify"]["seeds"])
              and len(set(g["identify"]["seeds"])) == len(g["identify"]["seeds"])),
        Cross(("hardware_seeds",), lambda g: isinstance(g["hardware_seeds"], list) and len(g["hardware_seeds"]) > 0
              and all(_number(v, True) for v in g["hardware_seeds"])
              and len(set(g["hardware_seeds"])) == len(g["hardware_seeds"])),
        Cross(("sim_dt_s", "loop_hz"), lambda g: _divides(g["loop_hz"], 1.0 / g["sim_dt_s"])),  # whole steps per tick
        Cross(("motor.deadband_v", "motor.supply_voltage_v"),
              lambda g: g["motor"]["deadband_v"] < g["motor"]["supply_voltage_v"]),
    ])


def _open_range(v: Any) -> bool:
    """[low, high] with low < high (a malformed value is left to the key's own rule)."""
    return not (isinstance(v, list) and len(v) == 2 and all(_number(x) for x in v)) or v[0] < v[1]


# --- design: pipeline/design/config.py, conf/design/*.yaml (sizes in m, shares in %, tensions in N) -------------
DESIGN = Meaning(
    rules={"seed": "int >=0", "n_trials": "int >=1", "startup_trials": "int >=0", "workers": "int >=1",
           "storage": "str nonempty", "grid_step_m": "num >0", "final_grid_step_m": "num >0",
           "finalists_max": "int >=1", "pulley_travel_m": "num >=0", "patterns": "any", "objectives": "any",
           "ranges": "any", "ranges.width_m": "pair >0 ordered", "ranges.height_m": "pair >0 ordered",
           "ranges.attach_offset_frac": "pair >=0 <=1 ordered",
           "reference": "any", "reference.rotation_scale": "num >0", "reference.tension_min": "num >=0",
           "reference.tension_max": "num >0", "reference.stride": "int >=1", "reference.final_stride": "int >=1",
           "constraints": "any", "constraints.worst_case_pct_min": "num >=0 <=100",
           "constraints.reference_infeasible_pct_max": "num >=0 <=100",
           "held_out_orientations": "int >=1", "deck_thickness_m": "num >0", "mass_model": "str choice=parts|fixed"},
    cross=[Cross((f"ranges.{k}",), lambda g, k=k: _open_range(g["ranges"][k]))  # empty range: nothing to search
           for k in ("width_m", "height_m", "attach_offset_frac")]
    + [Cross(("reference.tension_min", "reference.tension_max"),
             lambda g: g["reference"]["tension_min"] < g["reference"]["tension_max"])])

# --- ship: pipeline/ship/config.py, conf/ship/*.yaml (the hull-dependent checks run in pipeline/ship/) ------------
SHIP = Meaning(
    rules={
        "name": "str", "rho_kg_m3": "num >0", "g_m_s2": "num >0", "speed_mps": "num >=0", "closed_form": "any",
        "hull": "any", "hull.length_m": "num >0", "hull.beam_m": "num >0", "hull.draft_m": "num >0",
        "hull.depth_m": "num >0", "hull.displacement_t": "num >0", "hull.cb": "num >=0 <=1", "hull.cm": "num >=0 <=1",
        "hull.kg_m": "num >0", "hull.gyration": "any", "hull.gyration.roll_beam": "num >0",
        "hull.gyration.pitch_length": "num >0", "hull.gyration.yaw_length": "num >0",
        "hull.roll_damping_ratio": "num >=0",
        "station_keeping": "any", "station_keeping.period_s": "num >0", "station_keeping.damping_ratio": "num >0",
        "mesh": "any", "mesh.panels_length": "int >=2", "mesh.panels_girth": "int >=2", "mesh.panels_lid": "int >=2",
        "mesh.displacement_tol": "num >0",
        # ω > 0: capytaine's diffraction at ω = 0 is NaN; the long-wave heading off the axes, where the pitch
        # (i k cos μ) or roll (−i k sin μ) limit is 0 and its relative error undefined
        "bem": "any", "bem.omega_rad_s": "list3 >0", "bem.heading_deg": "list3 >=0",
        "bem.long_wave_omega_rad_s": "num >0", "bem.long_wave_heading_deg": "num >0 <360 !=90 !=180 !=270",
        "bem.n_jobs": "int >=1",
        "bem.mesh_convergence": "bool",
        "validation": "any", "validation.hemisphere_resolution": "pair int >=4", "validation.ka_max": "num >0",
        "deck": "any", "deck.name": "str", "deck.point_m": "list3", "deck.rms_record_s": "num >0",
        "deck.rms_dt_s": "num >0",
        "operability": "any", "operability.limits": "any", "operability.limits.roll_deg": "?num >0",
        "operability.limits.pitch_deg": "?num >0", "operability.limits.vertical_velocity_m_s": "?num >0",
        "operability.heading_deg": "list3 >=0", "operability.speed_kn": "any",
    },
    coupled=[Coupled(("deck.point_m", "hull.length_m", "hull.beam_m", "hull.draft_m", "hull.depth_m"),
                     ("deck.point_m",)),
             Coupled(("bem.omega_rad_s",), ("bem.omega_rad_s",)), Coupled(("bem.heading_deg",), ("bem.heading_deg",)),
             Coupled(("operability.heading_deg",), ("operability.heading_deg",))],
    # the spectral-vs-time RMS check needs a record of at least 1000 samples (its own sampling error ≳ 1/√(2n))
    cross=[Cross(("deck.rms_dt_s", "deck.rms_record_s"),
                 lambda g: g["deck"]["rms_record_s"] / g["deck"]["rms_dt_s"] >= 1000)],
    delegated={"closed_form": "trajectory"})

MEANINGS: dict[str, Meaning] = {"bound": BOUND, "calibration": CALIBRATION, "camera": CAMERA, "controller": CONTROLLER,
                                "design": DESIGN,
                                "landing": LANDING, "plant": PLANT, "report": REPORT, "rig": RIG, "s4": S4, "sensors": SENSORS,
                                "ship": SHIP, "trajectory": TRAJECTORY, "workspace": WORKSPACE}

# --- top-level keys: pipeline/engine/config.py --------------------------------------------------------------------
TOP_LEVEL_INVALID = [
    ("seed=1.5", "seed"), ("seed=abc", "seed"), ("seed=true", "seed"), ("seed=null", "seed"), ("seed=???", "seed"),
    ("stages=calibration", "stages"), ("stages=[1,2]", "stages"), ("stages=null", "stages"),
    ("rerun=5", "rerun"), ("rerun=[1]", "rerun"),
    ("cache.dir=''", "cache.dir"), ("cache.dir=null", "cache.dir"), ("cache.dir=[1]", "cache.dir"),
]

# --- known gaps: cases the meaning rejects but the validator accepts or turns into a traceback ---------------
# (key, override value, option choices, reason). test_known_gap marks each xfail(strict=True) for its owner, and
# the fuzz test leaves the key's meaning-level values alone. (Found and since fixed by the camera owner:
# camera.output.jpeg_quality unchecked, camera.ship=5 a TypeError, camera.ship only checked when the stage ran.)
KNOWN_GAPS: list[tuple[str, str, dict, str]] = []
GAP_KEYS = {k for k, *_ in KNOWN_GAPS}
