"""The ``sensors`` group's typed config: the hardware twin (motors, cables, load cells, radio, PID), the tension
fusion and the identification of sensors=paper_hardware (seed §4.2–4.3, §8.1; issue 26).

The meaning and source of every value is in conf/sensors/hardware.yaml (and paper_hardware.yaml for the fitted
ranges); this module holds the types and the checks, run by ``Schema.__post_init__`` when the engine builds the
object (a ConfigError naming the full key). Contract keys used by other tools: ``sensors.update_hz``
(desired-tension update rate, 1 or 10 Hz in the seed) and ``sensors.feedback`` (``loadcell`` | ``fused`` |
``oracle``, the true tension: the ceiling of any estimator). A light module: the twin (pipeline/sensing/twin.py)
reads the object through :meth:`Schema.as_dict` and pipeline/sensing/params.py, never the other way round.
"""
from __future__ import annotations

import copy
import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

from omegaconf import MISSING

from pipeline.engine.keys import walk
from pipeline.errors import ConfigError, finite, non_negative, positive, require
from pipeline.sensing.modes import FEEDBACKS, FEEDFORWARDS, FILTERS, PID_MODES

if TYPE_CHECKING:
    from pipeline.rig import Rig

GROUP = "sensors"
SOURCES = ("model", "twin")
NOISE_UNITS = ("kgf", "N")
FITS = ("plain", "robust")


@dataclass
class Motor:
    stall_torque_nm: float = MISSING
    no_load_speed_rpm: float = MISSING
    stall_current_a: float = MISSING
    supply_voltage_v: float = MISSING
    gear_ratio: float = MISSING
    encoder_cpr: float = MISSING
    rotor_inertia_kgm2: float = MISSING
    roller_radius_m: float = MISSING
    deadband_v: float = MISSING
    supply_resistance_ohm: float = MISSING


@dataclass
class Cable:
    series_compliance_m_per_n: float = MISSING
    damping_n_s_per_m: float = MISSING
    friction_n: float = MISSING
    friction_coef: float = MISSING
    friction_speed_m_per_s: float = MISSING
    homing_error_m: float = MISSING
    stiffness_error: float = MISSING


@dataclass
class LoadCell:
    rate_hz: float = MISSING
    latency_s: float = MISSING
    noise_sigma: list[float] = MISSING
    noise_unit: str = MISSING
    sensor_ids: list[int] = MISSING
    fit: str = MISSING
    lowpass_hz: float = MISSING


@dataclass
class Pid:
    """``simc``: gains from the loop's delay (pid.simc_pi, τ_c = tau_c_factor · θ; K_d = K_p T_d with the
    derivative time T_d = derivative_time_factor · θ); ``fixed``: kp, ki, kd."""

    mode: str = MISSING
    tau_c_factor: float = MISSING
    kp: float = MISSING
    ki: float = MISSING
    kd: float = MISSING
    derivative_filter_s: float = MISSING
    limit_v: float = MISSING
    reset_on_update: bool = MISSING
    derivative_time_factor: float = MISSING


@dataclass
class Fusion:
    """Noise model of the tension estimators (kalman.py, complementary.py) and which filter is ``fused``."""

    filter: str = MISSING                    # which Kalman filter is the ``fused`` feedback (per_cable | joint)
    process_voltage_v: float = MISSING       # command change the motor model turns into σ_a (kalman.motor_accel_std)
    offset_walk_n_per_sqrt_s: float = MISSING   # N/√s
    encoder_model_std_n: float = MISSING     # N, unmodelled encoder-tension error added to the quantisation
    dynamic_tension_std_n: float = MISSING   # N, σ_d of the Gauss–Markov tension share the encoder misses (kalman.py)
    dynamic_tension_time_s: float = MISSING  # s, its correlation time T_d
    command_accel_share: float = MISSING     # β of kalman.py: share of the commands' motor acceleration added to σ_a
    complementary_hz: float = MISSING        # crossover of the complementary filter


@dataclass
class Dropouts:
    """Radio and encoder faults of the twin (probabilities per packet, value or tick; one outage window)."""

    packet_loss: float = MISSING       # probability a load-cell packet never arrives
    nan_prob: float = MISSING          # probability one value of an arriving packet is NaN
    encoder_loss: float = MISSING      # probability the encoder read of a tick fails
    outage_start_s: float = MISSING
    outage_s: float = MISSING          # every packet sampled in [start, start + outage) is lost


@dataclass
class MotionScale:
    translation: float = MISSING   # factor on surge, sway, heave about home (and their rates)
    rotation: float = MISSING      # factor on roll, pitch, yaw about home (and their rates)


@dataclass
class Regime:
    """A loop regime run beside the configured one (ablation): where does 10 Hz track worse than 1 Hz?"""

    name: str = MISSING
    desired_source: str = MISSING
    tau_c_factor: float = MISSING


@dataclass
class Uncertain:
    """A parameter the identification fits (stage identify): a numeric key of this group and its physical range."""

    key: str = MISSING       # dotted key inside sensors, e.g. motor.deadband_v
    low: float = MISSING
    high: float = MISSING
    step: float = 0.0        # > 0: the fit tries only low + k·step (a value whose evaluation is costly to vary)


@dataclass
class Identify:
    """Budget of the identification (stage identify, pipeline/sensing/identify.py)."""

    n_trials: int = MISSING          # Optuna trials (parameter vectors evaluated)
    batch: int = MISSING             # trials asked and evaluated together (one batched twin call)
    startup_trials: int = MISSING    # random trials before TPE models the objective
    seeds: list[int] = MISSING       # noise seeds each trial is averaged over (>= 3)
    sampler_seed: int = MISSING      # the sampler's seed
    sensitivity_step: float = MISSING  # relative step of the finite-difference sensitivities at the fit


@dataclass
class Schema:
    """The sensors group (conf/sensors/<option>.yaml)."""

    name: str = MISSING
    update_hz: float = MISSING
    feedback: str = MISSING
    desired_source: str = MISSING
    feedforward: str = MISSING
    loop_hz: float = MISSING
    sim_dt_s: float = MISSING
    seed: int = MISSING
    nis_seeds: list[int] = MISSING
    ablation: bool = MISSING
    motion_scale: MotionScale = field(default_factory=MotionScale)
    motor: Motor = field(default_factory=Motor)
    cable: Cable = field(default_factory=Cable)
    loadcell: LoadCell = field(default_factory=LoadCell)
    pid: Pid = field(default_factory=Pid)
    fusion: Fusion = field(default_factory=Fusion)
    dropouts: Dropouts = field(default_factory=Dropouts)
    regimes: list[Regime] = MISSING
    hardware_seeds: list[int] = MISSING
    uncertain: list[Uncertain] = MISSING
    identify: Identify = field(default_factory=Identify)

    def __post_init__(self) -> None:
        check(self.as_dict())

    def as_dict(self) -> dict[str, Any]:
        """The values as a plain nested dict (``sensors.*`` keys; lists of dicts for regimes and uncertain)."""
        return asdict(self)

    def check_rig(self, rig: Rig, caller: str, fix: str) -> None:
        """The twin needs the seed's hardware on ``rig``: one load cell per cable, in its upper/lower cable groups;
        else ConfigError starting with ``caller`` (the key that asks for the twin), ending with ``fix``."""
        ids = self.loadcell.sensor_ids
        if rig.m != len(ids) or set(rig.groups) != {"upper", "lower"}:
            raise ConfigError(f"{caller} needs the seed's hardware, one load cell per cable ({len(ids)} in "
                              f"sensors.loadcell.sensor_ids) in its upper/lower cable groups; rig {rig.name} has "
                              f"{rig.m} cables and groups {sorted(rig.groups) or 'none'} — {fix}")


def _one_of(cfg: dict[str, Any], key: str, options: tuple[str, ...]) -> None:
    value = walk(cfg, key)
    require(value in options, f"sensors.{key}", f"must be one of {', '.join(options)}; got {value!r}")


def _divides(cfg: dict[str, Any], key: str, rate: float, loop: float) -> None:
    ratio = loop / rate
    require(abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1, f"sensors.{key}",
            f"must divide sensors.loop_hz = {loop:g} Hz (e.g. 1, 10 or {loop:g}); got {rate:g}")


def _probability(cfg: dict[str, Any], key: str) -> None:
    finite(cfg, GROUP, key)
    value = walk(cfg, key)
    require(0.0 <= value < 1.0, f"sensors.{key}", f"must be a probability in [0, 1); got {value!r}")


def _seeds(cfg: dict[str, Any], key: str, at_least: int) -> None:
    seeds = list(walk(cfg, key))
    require(len(seeds) >= at_least and len(set(seeds)) == len(seeds) and
            all(isinstance(v, int) and not isinstance(v, bool) for v in seeds), f"sensors.{key}",
            f"must be a list of at least {at_least} distinct integers, e.g. [0, 1, 2]; got {seeds!r}")


def _uncertain(cfg: dict[str, Any]) -> None:
    """Each range non-empty and physical at both ends (the group's own checks on the value set to each end)."""
    keys = [u["key"] for u in cfg["uncertain"]]
    for i, u in enumerate(cfg["uncertain"]):
        at, key = f"sensors.uncertain[{i}]", u["key"]
        try:
            value = walk(cfg, key)
        except (KeyError, TypeError):
            raise ConfigError(f"{at}.key: {key!r} is not a key of the sensors group") from None
        require(isinstance(value, (int, float)) and not isinstance(value, bool) and keys.count(key) == 1,
                f"{at}.key", f"must name a numeric sensors key once; {key!r} is {value!r}")
        low, high, step = u["low"], u["high"], u["step"]
        require(all(isinstance(v, (int, float)) and math.isfinite(v) for v in (low, high)) and low < high,
                f"{at}", f"the range [low, high] of {key} must be finite and non-empty; got [{low}, {high}]")
        require(isinstance(step, (int, float)) and 0 <= step <= high - low, f"{at}.step",
                f"must be 0 (continuous) or a step within the range; got {step!r}")
        for end in ("low", "high"):
            probe = with_values({**cfg, "uncertain": []}, {key: u[end]})
            try:
                check(probe)
            except ConfigError as exc:
                raise ConfigError(f"{at}.{end}: {key} = {u[end]} is outside physics ({exc})") from None


def check(cfg: dict[str, Any]) -> None:
    """The group as a plain dict: positive rates, noise, stiffness and motor data; rates dividing the loop; known
    switches; probabilities; each uncertain range non-empty and physical at both ends."""
    require(bool(cfg["name"]), "sensors.name", "must name the sensor set, e.g. hardware")
    for key, options in (("feedback", FEEDBACKS), ("desired_source", SOURCES), ("feedforward", FEEDFORWARDS),
                         ("loadcell.noise_unit", NOISE_UNITS), ("loadcell.fit", FITS), ("pid.mode", PID_MODES),
                         ("fusion.filter", FILTERS)):
        _one_of(cfg, key, options)
    positive(cfg, GROUP, "update_hz", "loop_hz", "sim_dt_s", "motion_scale.translation", "motion_scale.rotation",
             "loadcell.rate_hz", "loadcell.lowpass_hz",
             "fusion.process_voltage_v", "cable.friction_speed_m_per_s", "fusion.offset_walk_n_per_sqrt_s",
             "fusion.encoder_model_std_n", "fusion.dynamic_tension_std_n", "fusion.dynamic_tension_time_s",
             "fusion.complementary_hz", "pid.tau_c_factor",
             "pid.derivative_filter_s", "pid.limit_v",
             *(f"motor.{k}" for k in ("stall_torque_nm", "no_load_speed_rpm", "stall_current_a", "supply_voltage_v",
                                      "gear_ratio", "encoder_cpr", "rotor_inertia_kgm2", "roller_radius_m")))
    non_negative(cfg, GROUP, "fusion.command_accel_share", "loadcell.latency_s", "motor.deadband_v",
                 "cable.series_compliance_m_per_n",
                 "cable.damping_n_s_per_m", "cable.friction_n", "cable.friction_coef", "motor.supply_resistance_ohm",
                 "cable.homing_error_m", "cable.stiffness_error", "pid.kp", "pid.ki", "pid.derivative_time_factor",
                 "pid.kd", "dropouts.outage_start_s", "dropouts.outage_s")
    require(isinstance(cfg["seed"], int) and not isinstance(cfg["seed"], bool), "sensors.seed",
            f"must be an integer; got {cfg['seed']!r}")
    seeds = list(cfg["nis_seeds"])
    require(len(seeds) > 0 and len(set(seeds)) == len(seeds) and all(isinstance(v, int) and not isinstance(v, bool)
                                                                    for v in seeds), "sensors.nis_seeds",
            f"must be a non-empty list of distinct integers, e.g. [0, 1, 2]; got {seeds!r}")
    _seeds(cfg, "hardware_seeds", 1)
    _seeds(cfg, "identify.seeds", 3)
    for key in ("n_trials", "batch", "startup_trials"):
        value = walk(cfg, f"identify.{key}")
        require(isinstance(value, int) and not isinstance(value, bool) and value >= 1, f"sensors.identify.{key}",
                f"must be an integer >= 1; got {value!r}")
    positive(cfg, GROUP, "identify.sensitivity_step")
    for key in ("ablation", "pid.reset_on_update"):
        node = walk(cfg, key)
        require(isinstance(node, bool), f"sensors.{key}", f"must be true or false; got {node!r}")
    for key in ("packet_loss", "nan_prob", "encoder_loss"):
        _probability(cfg, f"dropouts.{key}")
    loop = float(cfg["loop_hz"])
    for key, rate in (("update_hz", cfg["update_hz"]), ("loadcell.rate_hz", cfg["loadcell"]["rate_hz"])):
        _divides(cfg, key, float(rate), loop)
    require(abs(loop / 10.0 - round(loop / 10.0)) < 1e-9, "sensors.loop_hz",
            f"must be a multiple of 10 Hz so that the seed's 1 Hz and 10 Hz tests can run; got {loop:g}")
    ratio = 1.0 / (loop * cfg["sim_dt_s"])
    require(abs(ratio - round(ratio)) < 1e-9 and round(ratio) >= 1, "sensors.sim_dt_s",
            f"must divide the control tick 1/sensors.loop_hz = {1.0 / loop:g} s; got {cfg['sim_dt_s']}")
    motor = cfg["motor"]
    require(motor["deadband_v"] < motor["supply_voltage_v"], "sensors.motor.deadband_v",
            f"must be below sensors.motor.supply_voltage_v ({motor['supply_voltage_v']}); got {motor['deadband_v']}")
    require(cfg["loadcell"]["latency_s"] < 1.0, "sensors.loadcell.latency_s",
            f"must be below 1 s (the radio latency, not a gap); got {cfg['loadcell']['latency_s']}")
    names = [r["name"] for r in cfg["regimes"]]
    for i, r in enumerate(cfg["regimes"]):
        key = f"sensors.regimes[{i}]"
        require(bool(r["name"]) and names.count(r["name"]) == 1, f"{key}.name",
                f"must be a unique, non-empty name; got {r['name']!r}")
        require(r["desired_source"] in SOURCES, f"{key}.desired_source",
                f"must be one of {', '.join(SOURCES)}; got {r['desired_source']!r}")
        require(math.isfinite(r["tau_c_factor"]) and r["tau_c_factor"] > 0, f"{key}.tau_c_factor",
                f"must be > 0; got {r['tau_c_factor']!r}")
    ids = list(cfg["loadcell"]["sensor_ids"])
    require(len(ids) >= 6 and len(set(ids)) == len(ids) and all(isinstance(i, int) for i in ids),
            "sensors.loadcell.sensor_ids",
            f"needs distinct calibration sensor ids, one per cable in cable order (at least 6); got {ids}")
    sigma = list(cfg["loadcell"]["noise_sigma"])
    require(len(sigma) == len(ids), "sensors.loadcell.noise_sigma",
            f"needs one value per load cell ({len(ids)}, as sensors.loadcell.sensor_ids); got {len(sigma)}")
    for i, v in enumerate(sigma):
        require(isinstance(v, (int, float)) and not isinstance(v, bool) and v == v and 0 < v < float("inf"),
                f"sensors.loadcell.noise_sigma[{i}]", f"must be a finite number > 0; got {v!r}")
    _uncertain(cfg)


def with_values(sensors: dict[str, Any], values: dict[str, float]) -> dict[str, Any]:
    """A deep copy of the ``sensors`` dict with each dotted key of ``values`` set (as a float)."""
    out = copy.deepcopy(dict(sensors))
    for key, value in values.items():
        node = out
        *path, leaf = key.split(".")
        for part in path:
            node = node[part]
        node[leaf] = float(value)
    return out
