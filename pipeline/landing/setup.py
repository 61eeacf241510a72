"""The experiment's Setup from the run's configs (plain dicts for the untyped camera/trajectory/ship groups), with
the checks that need more than one group: the markers in the image at the hover altitude, the landing window inside
the record."""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.control.landing import Landing
from pipeline.errors import ConfigError, require
from pipeline.landing.chance import scaled_limits
from pipeline.landing.experiment import CameraSetup, Setup
from pipeline.landing.stats import CONTACT_MARGIN_S
from pipeline.landing.twin import TwinSpec
from pipeline.motion.params import generate
from pipeline.vision.camera import camera_from_fov
from pipeline.vision.deck import deck_from_diameter
from pipeline.vision.render import Look


def camera_setup(c: Mapping[str, Any], L: Landing) -> CameraSetup:
    """The camera group's camera, look, detector and fallback; the landing group's markers; the case-2 frame rate."""
    try:
        deck = deck_from_diameter(L.markers.circle_diameter_m, L.markers.marker_diameter_m, c["bow_scale"])
    except ValueError as exc:
        raise ConfigError(f"landing.markers.marker_diameter_m: {exc}") from None
    look = c["look"]
    return CameraSetup(camera_from_fov(*c["resolution"], *np.radians(c["focal_angles_deg"])), deck,
                       Look(look["background"], look["foreground"], look["blur_sigma_px"], look["exposure"],
                            c["noise_std"]),
                       c["detector"], int(c["downscale"]), bool(c["refine_centroids"]),
                       float(np.radians(c["small_tilt_deg"])), c["fallback"], float(c["case2"]["frame_rate_hz"]))


def check_view(cam: CameraSetup, L: Landing, fov_deg: list[float], max_tilt: float) -> None:
    """The whole pattern (circle, bow marker, 4 σ of hover error) stays inside the narrower half field of view at
    the hover altitude, for deck tilts up to ``max_tilt`` (rad): else one line naming landing.hover.altitude_m."""
    h = L.hover.altitude_m
    r = 0.5 * L.markers.circle_diameter_m + 0.5 * L.markers.marker_diameter_m * cam.deck.bow_scale
    reach = r + 4.0 * L.hover.noise_m
    half = np.radians(min(fov_deg)) / 2.0
    need = reach / np.tan(half) + r * np.sin(max_tilt)
    require(h >= need, "landing.hover.altitude_m",
            f"at {h} m the markers (circle {L.markers.circle_diameter_m} m, hover error {L.hover.noise_m} m) leave "
            f"the camera's {min(fov_deg)}° field of view; hover at >= {need:.3f} m")


def ship_model(trajectory: dict, seed: int, bem: tuple[Path, dict, np.ndarray] | None = None
               ) -> tuple[tuple[Path, float, np.ndarray] | None, tuple[np.ndarray, np.ndarray]]:
    """(hydro folder, g, deck point) for kind ship_bem (None for kind ship), and the spectral model: the roll and
    pitch response amplitudes (rad, as the trajectory moves: times ship.rotation_scale) and encounter frequencies of
    the sea ``seed`` (landing.forecast.spectral_seed; no phases used). ``bem`` (kind ship_bem): the hydro stage's
    folder, the ship group's plain config and the CoG (m). Kind ship: the component table of
    pipeline.motion.params.generate is already scaled (sea.components took the scale), so it is used as it is;
    kind ship_bem: the BEM RAOs at the CoG are unscaled (pipeline.ship.trajectory.cog_components), so they are
    scaled here as pipeline.ship.trajectory.generate scales the deck's motion."""
    params = {**trajectory, "seed": seed}
    if trajectory["kind"] != "ship_bem":
        comp = generate(params).components
        assert comp is not None
        return None, (comp.amp[:, 3:5], comp.omega_e)
    assert bem is not None
    from pipeline.ship import store
    from pipeline.ship import trajectory as bem_trajectory
    folder, ship, cog = bem
    g = float(ship["g_m_s2"])
    r = bem_trajectory.deck_point(ship, np.asarray(cog, float))
    comp = bem_trajectory.cog_components(params, store.load(folder, g))
    return (folder, g, r), (comp.amp[:, 3:5] * float(trajectory["ship"]["rotation_scale"]), comp.omega_e)


def build(L: Landing, rig: Any, controller: Any, trajectory: dict, camera: Mapping[str, Any],
          hydro: tuple[Path, float, np.ndarray] | None, spectral: tuple[np.ndarray, np.ndarray],
          twin: TwinSpec | None = None) -> Setup:
    """The Setup (forecast kind still the configured one; ``auto`` is resolved by the stage after comparing);
    ``twin``: landing.plant=twin's hardware twin."""
    require(trajectory["kind"] in ("ship", "ship_bem"), "trajectory",
            f"the landing stage needs a ship trajectory (perry_ss6_bem, perry_ss6_paper, perry_ss6); got kind "
            f"{trajectory['kind']!r}")
    active = L.active(rig)
    require(active is not None, "landing.mass_kg", "must be > 0 for the drone-landing experiment")
    require(rig.platform_box is not None, "rig.platform.box", "the landing needs the platform's top face (a box)")
    t_end = L.hover.start_s + L.hover.max_wait_s + L.descent.time_s + CONTACT_MARGIN_S + L.after_s
    full = float(trajectory["duration_s"]) - float(trajectory["ramp_s"])
    require(t_end <= full, "landing.descent.time_s",
            f"hover.start_s + hover.max_wait_s + descent.time_s + {CONTACT_MARGIN_S} s contact window + after_s = "
            f"{t_end:g} s is longer than the record's full-amplitude motion (trajectory.duration_s - ramp_s = "
            f"{full:g} s); shorten the wait or the descent")
    require(L.hover.start_s >= float(trajectory["ramp_s"]), "landing.hover.start_s",
            f"must be >= trajectory.ramp_s = {trajectory['ramp_s']} s (the sea's fade-in); got {L.hover.start_s}")
    cam = camera_setup(camera, L)
    ship = trajectory["ship"]
    limits = scaled_limits(L.full_scale, float(ship["translation_scale"]), float(ship["rotation_scale"]))
    model = "spectral" if L.forecast.model == "auto" else L.forecast.model
    setup = Setup(rig, controller, L, trajectory, hydro, cam, limits, spectral, model, t_end, twin=twin)
    # the online AR has a model once it has ar_min_frames frames (forecast.Forecaster.update): fewer frames in the
    # wait and predictive never forecasts (every landing a timeout) and the calibration has no path to scale
    require(L.forecast.model != "ar" or setup.frames >= L.forecast.ar_min_frames, "landing.forecast.ar_min_frames",
            f"{L.forecast.ar_min_frames} frames of history before the AR fit, but the wait has only {setup.frames} "
            f"camera frames (floor(hover.max_wait_s x {cam.rate_hz:g} Hz) + 1): predictive would never forecast; "
            f"lower it to <= {setup.frames} or wait longer")
    return setup
