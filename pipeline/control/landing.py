"""The ``landing`` group's typed config, and the value the simulation uses: a drone landing on the platform
(seed §4.1.1: 1 kg at t = 5 s; the paper's reading: a point mass at the CoM). Values in conf/landing/<option>.yaml."""
from __future__ import annotations

import copy
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

from omegaconf import MISSING

from pipeline.engine.fields import setting
from pipeline.errors import ConfigError, in_range, non_negative, positive, require

if TYPE_CHECKING:
    from pipeline.rig.geometry import Rig

GROUP = "landing"
PAYLOADS = ("point_mass", "rigid")
POLICIES = ("immediate", "threshold", "predictive", "oracle")
"""Landing policies of the drone-landing experiment (pipeline/landing/policies.py)."""
FORECASTS = ("auto", "ar", "spectral")
"""predictive's forecaster: an AR model fitted online, a Kalman predictor on the ship's spectral model, or the one
of the two with the smaller measured forecast error (auto)."""
PLANTS = ("ideal", "twin")
"""The plant the rig is simulated on in the drone-landing experiment: the rigid-body model, or the identified hardware
twin of the ``sensors`` group (pipeline/landing/twin.py)."""
ESTIMATORS = ("paper", "fitEllipse", "fitEllipseDirect", "ippe", "sqpnp")
"""pipeline.vision.methods.METHODS (kept here as names: this module imports no OpenCV)."""
PNP = ("ippe", "sqpnp", "none")
"""The PnP alternatives the landing measures beside the estimator (none: not run)."""


@dataclass
class Drone:
    """The landed drone as a rigid body (``landing.payload: rigid``); its mass is ``landing.mass_kg``."""

    inertia_kgm2: list[list[float]] = MISSING  # about its CoM, body axes (kg m^2)
    com_height_m: float = MISSING      # CoM above its feet = above the deck's top face once landed
    feet_m: list[list[float]] = MISSING  # feet [x, y] about the CoM's vertical (m)
    deck_margin_m: float = MISSING     # a buildable deck: at least the feet's extent + 2 x this margin


@dataclass
class Hover:
    """The drone waiting above the pad (drone-landing experiment)."""

    start_s: float = MISSING           # it arrives in hover at this time of the record (after the sea's fade-in)
    max_wait_s: float = MISSING        # it gives up (a failed landing) when no descent has started after this wait
    altitude_m: float = MISSING        # camera height above the deck's top face at home
    noise_m: float = MISSING           # std of its position-hold error, each axis (m)
    noise_time_s: float = MISSING      # correlation time of that error (first-order Gauss-Markov)
    known_position_std_m: float = MISSING     # error of the drone's own estimate of that error (predictive conditions
    known_velocity_std_m_s: float = MISSING   #   the future error on it), position and rate, each axis


@dataclass
class Markers:
    """The camera group's marker pattern (9 disks, bow marker camera.bow_scale larger), sized to this deck."""

    circle_diameter_m: float = MISSING
    marker_diameter_m: float = MISSING


@dataclass
class Descent:
    """Cubic descent from the hover altitude to ``flare_m`` above the deck centre in ``time_s``, arriving at
    ``touchdown_speed_m_s``, then on at that speed until the feet meet the moving deck."""

    time_s: float = MISSING
    flare_m: float = MISSING
    touchdown_speed_m_s: float = MISSING


@dataclass
class Gear:
    """Landing gear as a linear spring-damper per landing (all feet together)."""

    stiffness_n_m: float = MISSING
    damping_n_s_m: float = MISSING


@dataclass
class FullScale:
    """Full-scale touchdown limits (each cited in the YAML); scaled by the trajectory's scale factors."""

    roll_deg: float = MISSING
    pitch_deg: float = MISSING
    vz_m_s: float = MISSING            # relative vertical velocity of the feet and the deck at contact
    lateral_m: float = MISSING         # horizontal offset of the drone's CoM from the deck centre at contact


@dataclass
class Forecast:
    """predictive's deck-attitude forecaster (pipeline/landing/forecast.py)."""

    model: str = MISSING               # auto | ar | spectral
    order: int = MISSING               # states p of both models: AR order, 2 x the spectral model's oscillators
    measurement_std_deg: float = MISSING   # the camera estimate's error std the Kalman filter assumes
    level: float = MISSING             # predictive descends when the predicted P(all touchdown limits hold) >= level
    samples: int = MISSING             # sample paths of the forecast the touchdown probability is counted over
    ar_min_frames: int = MISSING       # frames of history before the online AR model is fitted
    compare_seas: int = MISSING        # seas (the first ones) whose full hover record scores ar vs spectral
    spectral_seed: int = MISSING       # the sea seed whose component amplitudes (no phases) give the spectral model
    calibration_seed: int = MISSING    # seas calibration_seed .. + calibration_seas - 1 (outside the landings) scale
    calibration_seas: int = MISSING    #   the forecast covariance per angle and horizon to their RMS error; 0 = off


@dataclass
class Output:
    """What the landing stage logs."""

    mcap_frames: int = MISSING         # camera frames of the first landing logged as foxglove.CompressedImage
    mcap_rate_hz: float = MISSING      # scene / pose messages per second in landing.mcap


@dataclass
class Landing:
    """A drone of ``mass_kg`` lands at ``time_s``; ``announced``: the controller's model is told (its mass).
    ``loaded`` (set by :meth:`active` for ``payload: rigid``): the rig carrying the drone as a rigid body
    (pipeline.rig.parts.loaded), whose mass, CoM and inertia the plant has from the landing on; None: a point
    mass at the CoM (only m changes)."""

    mass_kg: float = MISSING   # the drone's mass; 0 = no landing
    time_s: float = MISSING    # landing instant (s)
    announced: bool = MISSING  # True: the controller's model is told (the paper's model carried the mass)
    name: str = MISSING        # the option's name
    payload: str = MISSING     # point_mass (at the platform's CoM, the paper's reading) | rigid (landing.drone on deck)
    drone: Drone = field(default_factory=Drone)
    # --- the drone-landing experiment (stage landing, pipeline/landing/) ---
    policies: list[str] = MISSING      # immediate | threshold | predictive | oracle
    landings: int = MISSING            # landings per policy: one per sea, seeds seed .. seed + landings - 1
    seed: int = MISSING                # the first sea seed (replaces trajectory.seed); landing i uses seed + i
    plant: str = MISSING               # the plant the rig runs on: ideal | twin (the sensors group's hardware twin)
    twin_update_hz: float = MISSING    # plant twin: the desired-tension interface rate (must divide sensors.loop_hz)
    estimator: str = MISSING           # the camera estimator (pipeline.vision.methods); camera.fallback at small tilt
    pnp: str = MISSING                 # PnP run on the same frames beside it, its error measured: ippe | sqpnp | none
    after_s: float = MISSING           # simulated time after touchdown (tension and platform-error checks)
    processes: int = setting()         # worker processes of the Monte Carlo (cannot change a result)
    hover: Hover = field(default_factory=Hover)
    markers: Markers = field(default_factory=Markers)
    descent: Descent = field(default_factory=Descent)
    gear: Gear = field(default_factory=Gear)
    full_scale: FullScale = field(default_factory=FullScale)
    forecast: Forecast = field(default_factory=Forecast)
    output: Output = field(default_factory=Output)
    loaded: ClassVar[Any] = None   # not a config key: the loaded Rig of active(rig) (set per instance), else None

    def __post_init__(self) -> None:
        """Non-negative mass and time; payload a known one; the drone a rigid body (positive-definite inertia
        obeying the triangle inequality, CoM height > 0, at least 3 feet, margin >= 0). A config gives payload and
        drone (pipeline.engine.config refuses a missing key first); a bare Landing(mass, time, announced) is a point
        mass."""
        non_negative(vars(self), GROUP, "mass_kg", "time_s")
        if self.payload != MISSING:
            require(self.payload in PAYLOADS, "landing.payload", f"must be point_mass or rigid; got {self.payload!r}")
        if any(v != MISSING for v in vars(self.drone).values()):
            self.drone_body()
            non_negative(self.as_dict(), GROUP, "drone.deck_margin_m")
        if self.policies != MISSING:
            self._check_experiment()

    def _check_experiment(self) -> None:
        """The drone-landing experiment's keys (a config gives them all)."""
        d = self.as_dict()
        for p in self.policies:
            require(p in POLICIES, "landing.policies", f"unknown policy {p!r}; choose from {', '.join(POLICIES)}")
        require(len(self.policies) > 0 and len(set(self.policies)) == len(self.policies), "landing.policies",
                f"must list distinct policies, got {list(self.policies)}")
        require(self.plant in PLANTS, "landing.plant", f"must be one of {', '.join(PLANTS)}; got {self.plant!r}")
        require(self.estimator in ESTIMATORS, "landing.estimator",
                f"must be one of {', '.join(ESTIMATORS)}; got {self.estimator!r}")
        require(self.pnp in PNP, "landing.pnp", f"must be one of {', '.join(PNP)}; got {self.pnp!r}")
        require(self.forecast.model in FORECASTS, "landing.forecast.model",
                f"must be one of {', '.join(FORECASTS)}; got {self.forecast.model!r}")
        for key in ("landings", "processes", "forecast.order", "forecast.ar_min_frames", "forecast.compare_seas",
                    "forecast.samples"):
            v = _get(d, key)
            require(isinstance(v, int) and not isinstance(v, bool) and v >= 1, f"landing.{key}",
                    f"must be an integer >= 1, got {v!r}")
        for key in ("seed", "forecast.spectral_seed", "forecast.calibration_seed", "forecast.calibration_seas",
                    "output.mcap_frames"):
            v = _get(d, key)
            require(isinstance(v, int) and not isinstance(v, bool) and v >= 0, f"landing.{key}",
                    f"must be an integer >= 0, got {v!r}")
        positive(d, GROUP, "after_s", "twin_update_hz", "hover.max_wait_s", "hover.altitude_m", "hover.noise_time_s",
                 "hover.known_position_std_m", "hover.known_velocity_std_m_s",
                 "markers.circle_diameter_m", "markers.marker_diameter_m", "descent.time_s", "descent.flare_m",
                 "descent.touchdown_speed_m_s", "gear.stiffness_n_m",
                 "gear.damping_n_s_m", "forecast.measurement_std_deg", "output.mcap_rate_hz")
        non_negative(d, GROUP, "hover.start_s", "hover.noise_m")
        in_range(d, GROUP, "forecast.level", 0.0, 1.0)
        for key in ("roll_deg", "pitch_deg", "vz_m_s", "lateral_m"):   # no deck attitude meets a limit <= 0
            positive(d, GROUP, f"full_scale.{key}")
        require(self.forecast.order < self.forecast.ar_min_frames, "landing.forecast.ar_min_frames",
                f"must exceed landing.forecast.order = {self.forecast.order} (the AR fit needs more frames than "
                f"coefficients); got {self.forecast.ar_min_frames}")
        f = self.forecast
        require(f.calibration_seas == 0 or f.calibration_seed >= self.seed + self.landings
                or f.calibration_seed + f.calibration_seas <= self.seed, "landing.forecast.calibration_seed",
                f"the calibration seas {f.calibration_seed} .. {f.calibration_seed + f.calibration_seas - 1} overlap "
                f"the landings' seas {self.seed} .. {self.seed + self.landings - 1}; calibrate on other seas")
        dh = self.hover.altitude_m - self.descent.flare_m
        require(dh > 0, "landing.descent.flare_m",
                f"must be below landing.hover.altitude_m = {self.hover.altitude_m}; got {self.descent.flare_m}")
        require(self.descent.touchdown_speed_m_s * self.descent.time_s <= 3.0 * dh,
                "landing.descent.touchdown_speed_m_s",
                f"the cubic descent of {dh:g} m in {self.descent.time_s} s first climbs above the hover height (its "
                f"start rate 2 v T - 6 x {dh:g} m > 0) unless touchdown_speed_m_s <= 3 x {dh:g} m / time = "
                f"{3 * dh / self.descent.time_s:.3g}")

    def check_twin(self, sensors: Any, rig: Rig, plant: Any, controller: Any) -> None:
        """landing.plant=twin across groups (before any stage): the rig has the seed's load cells, the twin's PID
        feeds back the low-passed load cell (the loop run_plant simulates), the interface rate and, with
        plant.state_source=mocap, the motion capture's frame rate divide the twin's loop rate and its latency is
        shorter than the controller's horizon (an MPC's: a plan that ends before the newest frame's instant has
        nothing to act on), and the payload is the rigid drone (the twin carries its impact and body)."""
        sensors.check_rig(rig, "landing.plant: twin", "use landing.plant=ideal or a cube-family rig (rig=d0 ...)")
        require(sensors.feedback == "loadcell", "sensors.feedback",
                f"landing.plant=twin runs the twin's PID on the low-passed load cell (pipeline.sensing.hardware."
                f"run_plant: feedback loadcell); got {sensors.feedback!r}")
        require(self.payload == "rigid", "landing.payload",
                f"landing.plant=twin carries the drone as the rigid payload (its impact, its body); got "
                f"{self.payload!r}")
        rates = [("landing.twin_update_hz", self.twin_update_hz)]
        rates += [("plant.mocap.rate_hz", plant.mocap.rate_hz)] if plant.state_source == "mocap" else []
        horizon = getattr(controller, "horizon_s", None)
        if plant.state_source == "mocap" and horizon is not None:
            require(plant.mocap.latency_s < horizon, "plant.mocap.latency_s",
                    f"{plant.mocap.latency_s:g} s is not shorter than the landing controller's horizon "
                    f"controller.horizon_s = {horizon:g} s: it would plan only for instants already past")
        for key, r in rates:
            n = sensors.loop_hz / r
            require(round(n) >= 1 and abs(n - round(n)) < 1e-9, key,
                    f"{r:g} Hz does not divide the twin's loop rate sensors.loop_hz = {sensors.loop_hz:g} Hz (e.g. 1, "
                    f"10, {sensors.loop_hz:g})")

    def drone_body(self) -> Any:
        """The drone as pipeline.rig.parts.Drone (checked: ConfigError naming the landing.drone key)."""
        from pipeline.rig.parts import PartsError, drone_from_dict

        try:
            return drone_from_dict(self.as_dict())
        except PartsError as exc:
            raise ConfigError(str(exc)) from None

    def as_dict(self) -> dict:
        """The config values as a plain dict (``landing.*`` keys)."""
        return asdict(self)

    def active(self, rig: Rig | None = None) -> Landing | None:
        """This landing, or None when there is none (mass 0). With ``payload: rigid`` and the ``rig`` the drone
        lands on, a copy carrying ``loaded``, that rig with the drone on its deck (pipeline.rig.parts.loaded)."""
        if not self.mass_kg > 0:
            return None
        if self.payload != "rigid" or rig is None:
            return self
        from pipeline.rig.parts import PartsError, loaded

        out = copy.copy(self)   # not replace(): a stage's partial Landing keeps its undeclared fields unread
        try:
            object.__setattr__(out, "loaded", loaded(rig, self.drone_body(), "rigid"))
        except PartsError as exc:
            raise ConfigError(str(exc)) from None
        return out


def _get(d: dict, dotted: str) -> Any:
    for part in dotted.split("."):
        d = d[part]
    return d


Schema = Landing
