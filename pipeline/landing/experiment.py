"""One sea's landings: the deck reference, the rig tracking it, the hovering drone's camera estimates, each policy's
decision, descent and contact, the verdict, and the failures re-run with estimation / forecast / tracking replaced
by truth.

Per sea (seed s): the trajectory preset with ``seed = s`` is the deck reference; the rig tracks it under the
controller on the plant (once, shared by every policy: the drone hovers without touching it); the drone hovers
``hover.altitude_m`` above the deck's top face with a first-order Gauss–Markov position error; the camera renders
a frame at each camera period from ``hover.start_s`` (pipeline.vision: render, detect, the configured estimator
with the camera group's fallback, as the camera stage) — lazily, up to the last frame a policy reads, and shared
by the policies since the frames do not depend on them before their decision. A policy picks the frame at which
the descent starts (``decide``: immediate, threshold on the estimate, and the chance rule of pipeline.landing.chance
for predictive, on the Kalman forecast's sample paths, and for the oracle, on the true future); the feet meet the
deck (pipeline.landing.contact); the rig, now
carrying the drone (the loaded rig, unannounced: the controller's model is not told), is simulated for
``after_s`` from the plastic-impact state. Verdict: |roll|, |pitch|, |v_z,rel|, lateral offset within the scaled
limits and every control step's QP solved (the tensions then stay within their limits; a failed QP holds the last
feasible tensions, so a failure is where the limits would have been left).

``landing.plant: twin`` (pipeline/landing/twin.py): the tracking is the identified hardware twin's, its platform
states interpolated onto the plant grid (the twin ticks at 1/sensors.loop_hz); the touchdown re-runs the twin with
the drone's plastic impact and body on it; the tension check is then on the twin's TRUE tensions after the impact
(within [rig.tension_min, rig.tension_max]) besides every controller update's QP. The failures' re-run with the
tracking replaced by truth carries the drone on the ideal plant (the twin cannot start from the reference's state).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.control.factory import make_controller
from pipeline.control.landing import Landing
from pipeline.control.plant import Plant, PlatformModel
from pipeline.control.simulate import Reference, simulate
from pipeline.landing.chance import Limits, Prediction, predict, sample_paths, spline_matrix
from pipeline.landing.contact import Contact, descent_height, first_contact, gear_impact, plastic_jump, top_centre
from pipeline.landing.forecast import Forecaster, normalised_errors
from pipeline.landing.hover import GaussMarkov, hover_error
from pipeline.landing.stats import CONTACT_MARGIN_S
from pipeline.landing.twin import TwinRig, TwinSpec
from pipeline.motion.params import from_params
from pipeline.rig.kinematics import wrap_angle
from pipeline.rig.rotation import rotation_rpy
from pipeline.vision.camera import Camera
from pipeline.vision.deck import Deck
from pipeline.vision.evaluate import combined, run_images
from pipeline.vision.render import Look
from pipeline.vision.scene import View

CHUNK = 10
"""Frames rendered at a time when a policy reads past the rendered ones."""
FINE_STEP_S = 0.01
"""Grid of predictive's predicted touchdowns (the forecast's frames splined onto it)."""


@dataclass(frozen=True)
class CameraSetup:
    """The camera group's camera, look, detector and fallback, the landing group's markers."""

    cam: Camera
    deck: Deck
    look: Look
    detector: str
    downscale: int
    refine: bool
    small_tilt: float
    fallback: str
    rate_hz: float


@dataclass(frozen=True)
class Setup:
    """Everything a worker needs (picklable): the rig, its loaded twin, the controller config, the landing config,
    the trajectory preset (plain dict), the ship model's folder and deck point (kind ship_bem), the camera, limits,
    the spectral model (roll, pitch amplitudes (N,2) and encounter frequencies), the forecaster kind and its
    covariance calibration (None: uncalibrated), the tracked decks already simulated (the forecasters' compare
    seas, reused by the calibration's held-out seas and the landings: the same seed gives the same deck)."""

    rig: Any
    controller: Any
    landing: Landing
    trajectory: dict
    hydro: tuple[Path, float, np.ndarray] | None
    camera: CameraSetup
    limits: Limits
    spectral: tuple[np.ndarray, np.ndarray]
    forecast: str
    t_end: float
    scale: np.ndarray | None = None     # the forecast covariance's calibration (Forecaster.path), once measured
    twin: TwinSpec | None = None        # landing.plant twin: the hardware twin the rig runs on (None: ideal)
    tracked: Mapping[int, Deck_] = field(default_factory=dict)   # the compare seas' tracked decks, for sea_deck

    @property
    def frames(self) -> int:
        return int(np.floor(self.landing.hover.max_wait_s * self.camera.rate_hz + 1e-9)) + 1

    @property
    def top(self) -> float:
        return float(self.rig.platform_box[2])


class Worker:
    """The compiled pieces of one process: plants (free and loaded rig), the controller, the ship model."""

    def __init__(self, s: Setup) -> None:
        self.s = s
        model = PlatformModel(s.rig)
        dt = float(s.controller.plant_dt_s)
        self.plant = Plant(model, dt)
        self.loaded = s.landing.active(s.rig).loaded or s.rig     # type: ignore[union-attr]
        self.loaded_plant = Plant(PlatformModel(self.loaded), dt)
        self.controller = make_controller(s.controller, s.rig, model)
        self.twin = TwinRig(s.twin, s.rig, self.loaded, model, s.controller) if s.twin is not None else None
        self.feet = np.asarray(s.landing.drone_body().feet_m, float)
        self.ship = None
        self._ref: tuple[int, Reference] | None = None
        if s.hydro is not None:
            from pipeline.ship import store
            self.ship = store.load(s.hydro[0], s.hydro[1])

    def reference(self, seed: int) -> Reference:
        """The deck reference of sea ``seed`` (absolute pose on the plant grid, up to t_end); the last one is kept
        (the re-runs with perfect tracking use it again)."""
        if self._ref is not None and self._ref[0] == seed:
            return self._ref[1]
        params = {**self.s.trajectory, "seed": int(seed)}
        if self.ship is not None:
            from pipeline.ship import trajectory as bem
            traj = bem.generate(params, self.ship, self.s.hydro[2]).trajectory      # type: ignore[index]
        else:
            traj = from_params(params)
        home = np.r_[self.s.rig.home, self.s.rig.home_rpy]
        n = int(np.searchsorted(traj.t, self.s.t_end + 1e-9))
        ref = Reference(traj.t[:n], traj.pose[:n] + home, traj.vel[:n], traj.acc[:n]).resample(self.plant.dt)
        self._ref = (seed, ref)
        return ref


@dataclass
class Deck_:
    """One sea's deck as the drone meets it: plant grid t, platform states x (N,12) (tracked, or the reference for
    tracking = truth), top-face centre and normal, the hover error (N,3) and its process state (N,3,2)
    (pipeline.landing.hover)."""

    t: np.ndarray
    x: np.ndarray
    centre: np.ndarray
    normal: np.ndarray
    noise: np.ndarray
    hover: np.ndarray
    ref: Reference
    tau: np.ndarray        # tensions at the plant grid (N, m) while tracking (NaN for the reference)
    seed: int
    twin: bool = False     # tracked on the hardware twin (the touchdown re-runs it)


def sea_deck(w: Worker, seed: int, truth_tracking: bool = False) -> Deck_:
    """The tracked deck of sea ``seed`` (or the reference itself), with the drone's hover error; Setup.tracked's
    when that sea was tracked already."""
    s = w.s
    if not truth_tracking and seed in s.tracked:
        return s.tracked[seed]
    ref = w.reference(seed)
    if truth_tracking:
        x, tau = np.hstack([ref.pose, ref.vel]), np.full((len(ref.t), s.rig.m), np.nan)
    elif w.twin is not None:
        x, tau, _ = w.twin.deck(ref, seed)
    else:
        sim = simulate(w.plant, w.controller, ref)
        if not sim.completed:
            raise RuntimeError(f"sea {seed}: the platform left the frame at t = {sim.stop_time:.2f} s")
        x = sim.x
        k = np.clip(np.searchsorted(sim.t[sim.idx], ref.t, side="right") - 1, 0, len(sim.idx) - 1)
        tau = sim.tau[k]
    centre, normal = top_centre(x[:, :6], s.top)
    h = s.landing.hover
    hover = hover_error(np.random.default_rng([seed, 1]), ref.t, h.noise_m, h.noise_time_s)
    return Deck_(ref.t, x, centre, normal, hover[..., 1], hover, ref, tau, seed,
                 twin=w.twin is not None and not truth_tracking)


class Stream:
    """The camera estimates of one sea's hover, rendered lazily; ``truth``: the true deck attitude instead."""

    def __init__(self, s: Setup, d: Deck_, seed: int, truth: bool = False, keep: frozenset[int] = frozenset()) -> None:
        c = s.camera
        self.s, self.d, self.truth, self.keep = s, d, truth, keep
        self.t = s.landing.hover.start_s + np.arange(s.frames) / c.rate_hz
        self.j = np.clip(np.searchsorted(d.t, self.t - 1e-9), 0, len(d.t) - 1)
        home = np.r_[s.rig.home_rpy]
        self.true_rpy = wrap_angle(d.x[self.j, 3:6] - home)
        self.est = np.full((len(self.t), 3), np.nan)
        self.pnp = np.full((len(self.t), 3), np.nan)     # landing.pnp's estimate on the same frames
        self.done = 0
        self.rng = np.random.default_rng([seed, 2])
        self.images: dict[int, np.ndarray] = {}
        self.views: list[View] = []

    def view(self, k: int) -> View:
        j, s = self.j[k], self.s
        p = self.d.centre[j]
        off = self.d.noise[j]
        return View(rotation_rpy(self.d.x[j, 3:6])[0], p,
                    p + np.array([off[0], off[1], s.landing.hover.altitude_m + off[2]]))

    def rpy(self, k: int) -> np.ndarray:
        """The estimate (roll, pitch, yaw, rad; NaN when the frame gave none) at frame k."""
        if self.truth:
            return self.true_rpy[k]
        while self.done <= k:
            n = min(CHUNK, len(self.t) - self.done)
            idx = range(self.done, self.done + n)
            views = [self.view(i) for i in idx]
            c = self.s.camera
            est = self.s.landing.estimator
            extra = tuple(m for m in (c.fallback, self.s.landing.pnp) if m != "none")
            methods = tuple(dict.fromkeys((est, *extra)))
            res = run_images(c.cam, c.deck, self.t[list(idx)], views, c.look, self.rng, detector=c.detector,
                             downscale=c.downscale, methods=methods, refine=c.refine,
                             keep=frozenset(i - self.done for i in idx if i in self.keep))
            rpy = combined(res, c.small_tilt, c.fallback)[0] if est == "paper" else res.rpy[est]
            self.est[self.done:self.done + n] = rpy
            if self.s.landing.pnp != "none":
                self.pnp[self.done:self.done + n] = res.rpy[self.s.landing.pnp]
            self.views.extend(views)
            self.images.update({self.done + i: img for i, img in res.images.items()})
            self.done += n
        return self.est[k]


@dataclass
class Outcome:
    """One landing: the decision frame (None: timed out), contact, attitude at contact, impact, after-touchdown
    checks, the verdict's failed checks (empty = success) and the estimation error at the decision."""

    policy: str
    decided: int | None
    t_decide: float = np.nan
    t_contact: float = np.nan
    wait_s: float = np.nan
    roll: float = np.nan
    pitch: float = np.nan
    vz_rel: float = np.nan
    lateral: float = np.nan
    impulse: float = np.nan
    gear_peak_n: float = np.nan
    peak_tension: float = np.nan
    min_tension: float = np.nan
    qp_failures: int = 0
    platform_err_deg: float = np.nan
    est_err_deg: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    p_decide: float = np.nan               # the rule's predicted probability of a touchdown within the limits
    failed: tuple[str, ...] = ("timeout",)
    forecast: np.ndarray | None = None     # (frames, 2) predictive's forecast for the touchdown instant
    post: Any = None                       # the after-touchdown SimResult

    @property
    def success(self) -> bool:
        return not self.failed


def _interp(t: np.ndarray, y: np.ndarray, at: float) -> np.ndarray:
    j = int(np.clip(np.searchsorted(t, at) - 1, 0, len(t) - 2))
    f = (at - t[j]) / (t[j + 1] - t[j])
    return y[j] + f * (y[j + 1] - y[j])


def contact(w: Worker, d: Deck_, t_k: float) -> Contact | None:
    """The feet's first contact with the deck for a descent starting at t_k."""
    L = w.s.landing
    dsc = L.descent
    end = int(np.searchsorted(d.t, t_k + dsc.time_s + CONTACT_MARGIN_S))
    sl = slice(0, min(end, len(d.t)))
    return first_contact(d.t[sl], d.centre[sl], d.normal[sl], d.noise[sl, :2], d.noise[sl, 2], t_k,
                         L.hover.altitude_m, dsc.time_s, dsc.touchdown_speed_m_s, dsc.flare_m, w.feet)


def touchdown(w: Worker, d: Deck_, policy: str, k: int | None, t_k: float) -> Outcome:
    """Descent from frame k (time t_k), contact, the impact and the after-touchdown run; the verdict."""
    s, L = w.s, w.s.landing
    if k is None:
        return Outcome(policy, None)
    dsc, lim = L.descent, s.limits
    c = contact(w, d, t_k)
    if c is None or c.j + int(L.after_s / w.plant.dt) >= len(d.t):
        return Outcome(policy, k, t_k, failed=("record",))
    rpy = wrap_angle(_interp(d.t, d.x[:, 3:6], c.t) - np.asarray(s.rig.home_rpy))
    out = Outcome(policy, k, t_k, c.t, c.t - L.hover.start_s, float(rpy[0]), float(rpy[1]), c.vz_rel, c.lateral)
    m_d = w.loaded.mass - s.rig.mass
    imp = gear_impact(c.vz_rel, m_d, s.rig.mass, L.gear.stiffness_n_m, L.gear.damping_n_s_m)
    out.impulse, out.gear_peak_n = imp.impulse, imp.peak_force
    # the drone's velocity at contact: the deck centre's, plus its own descent rate relative to it
    j = c.j
    v_c = (d.centre[j] - d.centre[j - 1]) / (d.t[j] - d.t[j - 1])
    hd = descent_height(np.array([c.t - t_k]), L.hover.altitude_m, dsc.time_s, dsc.touchdown_speed_m_s,
                        dsc.flare_m)[1][0]
    v_drone = v_c + np.array([0.0, 0.0, hd])
    n = int(round(L.after_s / w.plant.dt)) + 1
    r = d.ref
    outside = False
    if d.twin:
        assert w.twin is not None
        after = w.twin.after(Reference(r.t[:j + n], r.pose[:j + n], r.vel[:j + n], r.acc[:j + n]), d.seed,
                             float(d.t[j]), lambda x: plastic_jump(x, s.rig, w.loaded, v_drone), tuple(v_drone))
        post, ref_pose, out.qp_failures = after.post, after.ref_pose, after.qp_failures
        outside = bool((post.tau < s.rig.tension_min).any() or (post.tau > s.rig.tension_max).any())
    else:
        x0 = plastic_jump(d.x[j], s.rig, w.loaded, v_drone)
        post = simulate(w.loaded_plant, w.controller,
                        Reference(r.t[j:j + n], r.pose[j:j + n], r.vel[j:j + n], r.acc[j:j + n]), None, x0)
        ref_pose = r.pose[j:j + len(post.t)]
        out.qp_failures = int((~post.ok).sum())
    out.post = post
    out.peak_tension, out.min_tension = float(post.tau.max()), float(post.tau.min())
    out.platform_err_deg = float(np.degrees(np.abs(wrap_angle(post.x[:, 3:5] - ref_pose[:, 3:5])).max()))
    failed = lim.failed(out.roll, out.pitch, out.vz_rel, out.lateral)
    if out.qp_failures or not post.completed or outside:
        failed.append("tension")
    out.failed = tuple(failed)
    return out


def horizon(s: Setup) -> int:
    """Camera frames from the decision to the feet reaching the deck centre's height: T + h_f / v."""
    d = s.landing.descent
    return int(round((d.time_s + d.flare_m / d.touchdown_speed_m_s) * s.camera.rate_hz))


def forecaster(s: Setup) -> Forecaster:
    f = s.landing.forecast
    return Forecaster(s.forecast, f.order, np.radians(f.measurement_std_deg) ** 2, f.ar_min_frames, s.spectral,
                      1.0 / s.camera.rate_hz, s.scale)


def window(s: Setup) -> int:
    """Camera frames spanning a descent's contact window (descent.time_s + CONTACT_MARGIN_S)."""
    return int(np.ceil((s.landing.descent.time_s + CONTACT_MARGIN_S) * s.camera.rate_hz - 1e-9))


class Touchdowns:
    """predictive's touchdown predictor on one sea (pipeline.landing.chance): the forecast's sample paths on a
    FINE_STEP_S grid over the contact window; the hover error's sample paths conditioned on the drone's estimate of
    its present error (pipeline.landing.hover: x_n = Fⁿ x₀ + the paths from zero, x₀ from the posterior); all
    seeded by the sea."""

    def __init__(self, w: Worker, seed: int) -> None:
        s, L = w.s, w.s.landing
        dsc, dt, hv = L.descent, 1.0 / s.camera.rate_hz, L.hover
        self.w, self.n = w, window(s)
        self.tau = np.arange(0.0, self.n * dt + 1e-9, FINE_STEP_S)
        self.h = descent_height(self.tau, hv.altitude_m, dsc.time_s, dsc.touchdown_speed_m_s, dsc.flare_m)[0]
        self.W = spline_matrix(self.n, dt, self.tau)
        S = L.forecast.samples
        self.z = np.random.default_rng([seed, 3]).standard_normal((2, S, self.n + 1))
        gm = GaussMarkov(hv.noise_m, hv.noise_time_s, FINE_STEP_S)
        rng = np.random.default_rng([seed, 4])
        free = gm.paths(rng.standard_normal((len(self.tau), S, 3)), np.zeros((S, 3, 2)))[..., 1]
        self.free = np.swapaxes(free, 0, 1)                                 # (S, N, 3): from x₀ = 0
        self.K, P = gm.posterior(hv.known_position_std_m, hv.known_velocity_std_m_s)
        self.x0 = sample_paths(np.zeros(2), P, rng.standard_normal((S * 3, 2))).reshape(S, 3, 2)   # about μ
        self.meas = rng.standard_normal((s.frames, 3, 2)) * [hv.known_position_std_m, hv.known_velocity_std_m_s]
        self.gm = gm
        self.home = np.asarray(s.rig.home_rpy, float)

    def hover(self, k: int, x_true: np.ndarray) -> np.ndarray:
        """Hover error sample paths (S, N, 3) at frame k given the true state x_true (3, 2): the drone's estimate
        (the error-free measurement + this frame's estimate error) conditions the start."""
        mu = (self.gm.measure(x_true) + self.meas[k]) @ self.K.T                 # (3, 2)
        return self.gm.from_start(self.free, mu[None] + self.x0)

    def __call__(self, fc: Forecaster, yaw: float, noise: np.ndarray) -> Prediction | None:
        """The touchdowns of a descent starting now, from the forecaster's joint roll and pitch forecast (the yaw
        held at its last estimate) and the hover error's sample paths ``noise`` (S, N, 3), None while the forecaster
        has no model."""
        paths = fc.path(self.n)
        if paths is None:
            return None
        roll, pitch = (sample_paths(m, c, z) @ self.W.T for (m, c), z in zip(paths, self.z, strict=True))
        rpy = np.stack([roll, pitch, np.full_like(roll, yaw)], axis=-1) + self.home
        return predict(self.tau, self.h, rpy, noise[..., :2], noise[..., 2], self.w.feet, self.home,
                       self.w.s.limits)


def truth(w: Worker, d: Deck_, t_k: float) -> Prediction:
    """The oracle's prediction: the true future (the tracked deck, the true hover error) on the plant grid."""
    L = w.s.landing
    dsc = L.descent
    j0 = int(np.searchsorted(d.t, t_k - 1e-12))
    end = int(np.searchsorted(d.t, t_k + dsc.time_s + CONTACT_MARGIN_S))
    tt = d.t[j0:end]
    h = descent_height(tt - t_k, L.hover.altitude_m, dsc.time_s, dsc.touchdown_speed_m_s, dsc.flare_m)[0]
    return predict(tt, h, d.x[None, j0:end, 3:6], d.noise[None, j0:end, :2], d.noise[None, j0:end, 2], w.feet,
                   np.asarray(w.s.rig.home_rpy, float), w.s.limits)


def decide(w: Worker, d: Deck_, stream: Stream, policy: str,
           truth_forecast: bool = False) -> tuple[int | None, float, np.ndarray | None]:
    """The frame at which ``policy`` starts the descent (None: none within the wait), the predicted probability of
    a touchdown within the limits there, and predictive's mean predicted touchdown roll and pitch per frame.
    predictive and oracle: the chance rule (pipeline.landing.chance), on the forecast or on the true future
    (``truth_forecast``: predictive with the oracle's knowledge, the same rule)."""
    lim = w.s.limits
    K = len(stream.t)
    if policy == "immediate":
        return 0, np.nan, None
    if policy == "threshold":
        for k in range(K):
            e = stream.rpy(k)
            if abs(e[0]) <= lim.roll and abs(e[1]) <= lim.pitch:
                return k, np.nan, None
        return None, np.nan, None
    if policy not in ("predictive", "oracle"):
        raise ValueError(f"unknown policy {policy!r}")
    level = w.s.landing.forecast.level
    if policy == "oracle" or truth_forecast:
        for k in range(K):
            prob = truth(w, d, float(stream.t[k])).prob      # one sample, the true future: 1 or 0
            if prob >= level:
                return k, prob, None
        return None, np.nan, None
    fc, td = forecaster(w.s), Touchdowns(w, d.seed)
    trace = np.full((K, 2), np.nan)
    yaw = 0.0
    for k in range(K):
        e = stream.rpy(k)
        fc.update(e)
        yaw = float(e[2]) if np.isfinite(e[2]) else yaw
        pred = td(fc, yaw, td.hover(k, d.hover[stream.j[k]]))
        if pred is None:
            continue
        if pred.contact.found.any():
            trace[k] = [np.nanmean(pred.roll), np.nanmean(pred.pitch)]
        if pred.prob >= level:
            return k, pred.prob, trace
    return None, np.nan, trace


def land(w: Worker, d: Deck_, stream: Stream, policy: str, truth_forecast: bool = False) -> Outcome:
    """One landing of ``policy`` on the deck d seen through ``stream``."""
    k, p, trace = decide(w, d, stream, policy, truth_forecast)
    out = touchdown(w, d, policy, k, float(stream.t[k]) if k is not None else np.nan)
    out.forecast, out.p_decide = trace, p
    if k is not None:
        e = stream.rpy(k) if not stream.truth else stream.true_rpy[k]
        out.est_err_deg = np.degrees(wrap_angle(e[:2] - stream.true_rpy[k, :2]))
    return out


def attribute(w: Worker, seed: int, d: Deck_, policy: str, ideal: Deck_ | None = None,
              ideal_stream: Stream | None = None) -> str:
    """Why a landing failed: the first of estimation, forecast, tracking whose replacement by truth makes it a
    success (each replaced alone), else other."""
    if policy in ("threshold", "predictive") and land(w, d, Stream(w.s, d, seed, truth=True), policy).success:
        return "estimation"
    if policy == "predictive" and land(w, d, Stream(w.s, d, seed), policy, truth_forecast=True).success:
        return "forecast"
    if ideal is None or ideal_stream is None:
        ideal = sea_deck(w, seed, truth_tracking=True)
        ideal_stream = Stream(w.s, ideal, seed)
    if land(w, ideal, ideal_stream, policy).success:
        return "tracking"
    return "other"


def run_sea(w: Worker, seed: int,
            keep: frozenset[int] = frozenset()) -> tuple[Deck_, Stream, dict[str, Outcome], dict[str, str]]:
    """Every policy on sea ``seed`` (one tracked deck, one frame stream), and the failures' causes (the re-runs
    with perfect tracking share one reference deck and its frame stream)."""
    d = sea_deck(w, seed)
    stream = Stream(w.s, d, seed, keep=keep)
    outs = {p: land(w, d, stream, p) for p in w.s.landing.policies}
    ideal = sea_deck(w, seed, truth_tracking=True) if not all(o.success for o in outs.values()) else None
    ideal_stream = Stream(w.s, ideal, seed) if ideal is not None else None
    causes = {p: attribute(w, seed, d, p, ideal, ideal_stream) for p, o in outs.items() if not o.success}
    return d, stream, outs, causes


def forecast_errors(w: Worker, d: Deck_) -> dict[str, np.ndarray]:
    """Forecast error (rad, (frames, 2)) of both forecasters over the descent time on the full hover over the
    tracked deck d, from the camera estimates, against the true deck attitude (NaN where a forecaster has none yet)."""
    s = w.s
    st = Stream(s, d, d.seed)
    h = horizon(s)
    out = {}
    for kind in ("ar", "spectral"):
        fc = forecaster(replace(s, forecast=kind))
        err = np.full((len(st.t), 2), np.nan)
        for k in range(len(st.t) - h):
            fc.update(st.rpy(k))
            got = fc.predict(h)
            if got is not None:
                err[k] = wrap_angle(got[0] - st.true_rpy[k + h, :2])
        out[kind] = err
    out["estimate"] = wrap_angle(st.est[:, :2] - st.true_rpy[:, :2])
    return out


def calibration_errors(w: Worker, seed: int) -> np.ndarray:
    """The forecaster's (as set up: calibrated or not) normalised path errors (forecast.normalised_errors) over the
    contact window on sea ``seed``'s hover, fed the reference deck's true roll and pitch at the camera frames (the
    camera estimate's measured error, 0.01°, is far below the forecast's) — on the twin, the tracked deck's (its
    tracking error is part of the motion the drone forecasts; on the ideal plant it is 0.008° RMS)."""
    s = w.s
    if w.twin is not None:
        d = sea_deck(w, seed)
        src_t, src_pose = d.t, d.x[:, :6]
    else:
        ref = w.reference(seed)
        src_t, src_pose = ref.t, ref.pose
    n = window(s)
    t = s.landing.hover.start_s + np.arange(s.frames + n) / s.camera.rate_hz
    home = np.asarray(s.rig.home_rpy, float)
    y = wrap_angle(np.column_stack([np.interp(t, src_t, src_pose[:, 3 + i]) for i in range(2)]) - home[:2])
    return normalised_errors(forecaster(s), y, n)
