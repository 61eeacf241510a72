"""Validate the plain dict of a ``trajectory`` config group: the first meaningless value of the kind in use, as
one ConfigError naming its key. Apart from the generators (:mod:`pipeline.motion.params`) so that validating a
config imports no scipy or pandas."""
from __future__ import annotations

from typing import Any

from pipeline import errors
from pipeline.engine.keys import walk
from pipeline.errors import ConfigError, require
from pipeline.motion.names import DOFS, RANGE_KEYS, SPECTRA, TRANSLATIONS


def _get(params: dict, dotted: str, prefix: str) -> Any:
    try:
        return walk(params, dotted)
    except KeyError:
        raise ConfigError(f"{prefix}.{dotted}: missing; add it to the trajectory config") from None


def _positive(params: dict, prefix: str, *keys: str) -> None:
    for key in keys:
        _get(params, key, prefix)
    errors.positive(params, prefix, *keys)


def _non_negative(params: dict, prefix: str, *keys: str) -> None:
    for key in keys:
        _get(params, key, prefix)
    errors.non_negative(params, prefix, *keys)


def _integer(params: dict, prefix: str, key: str, lo: int) -> None:
    value = _get(params, key, prefix)
    require(isinstance(value, int) and not isinstance(value, bool) and value >= lo, f"{prefix}.{key}",
            f"must be an integer >= {lo}, got {value!r}")


def _optional_positive(params: dict, prefix: str, key: str) -> None:
    if _get(params, key, prefix) is not None:
        _positive(params, prefix, key)


KINDS = ("periodic", "ship", "ship_bem")
"""periodic (Table 4.1), ship (closed-form box hull, pipeline.motion.rao), ship_bem (the BEM hull of the ``ship``
group at its deck point, pipeline.ship.trajectory: only the trajectory stage, which needs the hydro stage)."""


def check(params: dict, prefix: str = "trajectory") -> None:
    """Raise ConfigError("<prefix>.<key>: …") for the first meaningless value of the kind in use."""
    kind = _get(params, "kind", prefix)
    require(kind in KINDS, f"{prefix}.kind", f"must be one of {', '.join(KINDS)}, got {kind!r}")
    _integer(params, prefix, "seed", 0)
    _positive(params, prefix, "duration_s", "dt_s", "scale")
    _non_negative(params, prefix, "rest_s", "ramp_s")
    require(2 * params["ramp_s"] <= params["duration_s"], f"{prefix}.ramp_s",
            f"fade-in plus fade-out ({2 * params['ramp_s']} s) exceed duration_s ({params['duration_s']} s); "
            "shorten ramp_s")
    require(params["dt_s"] <= params["duration_s"], f"{prefix}.dt_s", "must not exceed duration_s")
    if kind == "periodic":
        for dof in DOFS:
            unit = "m" if dof in TRANSLATIONS else "deg"
            rng = _get(params, f"periodic.{dof}.range_{unit}", prefix)
            require(isinstance(rng, list) and len(rng) == 2 and rng[0] <= rng[1],
                    f"{prefix}.periodic.{dof}.range_{unit}", f"must be [low, high] with low <= high, got {rng!r}")
            _positive(params, prefix, f"periodic.{dof}.period_s")
        return
    for key in ("vessel.length_m", "vessel.beam_m", "vessel.draft_m", "sea.hs_m", "sea.modal_period_s",
                "translation_scale", "rotation_scale"):
        _positive(params, prefix, f"ship.{key}")
    _non_negative(params, prefix, "ship.vessel.speed_mps")
    spectrum = _get(params, "ship.sea.spectrum", prefix)
    require(spectrum in SPECTRA, f"{prefix}.ship.sea.spectrum", f"must be one of {SPECTRA}, got {spectrum!r}")
    _positive(params, prefix, "ship.sea.gamma")
    require(params["ship"]["sea"]["gamma"] >= 1, f"{prefix}.ship.sea.gamma", "must be >= 1 (1 = Bretschneider)")
    _get(params, "ship.sea.heading_deg", prefix)
    errors.in_range(params, prefix, "ship.sea.heading_deg", 0.0, 360.0, hi_open=True)
    _optional_positive(params, prefix, "ship.sea.spreading_s")
    for dof in DOFS:
        _optional_positive(params, prefix, f"ship.rao.{dof}.natural_period_s")
        _positive(params, prefix, f"ship.rao.{dof}.damping")
    _integer(params, prefix, "ship.components", 1)
    if kind == "ship_bem":
        require(_get(params, "ship.target_range", prefix) is None, f"{prefix}.ship.target_range",
                "must be null for kind ship_bem (the BEM motion is not rescaled; perry_ss6_paper rescales)")
    if _get(params, "ship.target_range", prefix) is not None:
        for key in RANGE_KEYS:
            _positive(params, prefix, f"ship.target_range.{key}")
