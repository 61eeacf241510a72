"""``rig_from_dict(cfg)``: the Rig of the ``rig`` config, built by its family's builder (``rig.family``)."""
from __future__ import annotations

import functools
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from pipeline.rig.caspr import caspr_rig_from_dict
from pipeline.rig.cube import cube_rig_from_dict, parts_of
from pipeline.rig.geometry import Rig, RigError, explicit_rig
from pipeline.rig.parts import Body, PartsError, fitting_violation, parts_body, platform_parts

BUILDERS = {"cube": cube_rig_from_dict, "explicit": explicit_rig, "caspr": caspr_rig_from_dict}


def rig_from_dict(cfg: Mapping[str, Any]) -> Rig:
    """The Rig of the plain ``rig`` config subtree (``OmegaConf.to_container(cfg.rig, resolve=True)``), built once
    per content in a process: a run's validation and every stage share one (immutable, hashable by identity)."""
    file = cfg.get("file")
    stamp = None
    if isinstance(file, str) and Path(file).is_file():   # a CASPR file edited in between is read again
        st = Path(file).stat()
        stamp = (st.st_mtime_ns, st.st_size)
    return _built(json.dumps(cfg, sort_keys=True), stamp)


@functools.lru_cache(maxsize=16)
def _built(text: str, stamp: tuple[int, int] | None) -> Rig:
    cfg = json.loads(text)
    family = cfg.get("family", "cube")
    if family not in BUILDERS:
        raise RigError(f"rig.family: unknown family {family!r}; use {', '.join(BUILDERS)}")
    return BUILDERS[family](cfg)


def described_parts(cfg: Mapping[str, Any]) -> Body | None:
    """The parts-based mass properties of the rig config's platform whatever its ``mass_model`` (builder
    constraints not checked: D0's electronics hang below its 25 mm block; parts intersecting each other, the deck
    or a fitting, or outside the deck, are refused), None when no deck is described."""
    p = cfg.get("platform") or {}
    if not p.get("deck"):
        return None
    if cfg.get("family", "cube") == "cube":
        return parts_of(p, p["width"], p["height"], p["attach_offset"], check_builder=False)
    if cfg.get("family") == "explicit" and p.get("box") is not None:
        b = np.asarray(cfg["cables"]["attachments"], float)
        try:
            parts = platform_parts(p, np.asarray(p["box"], float) / 2.0, b)
        except PartsError as exc:
            raise RigError(str(exc)) from None
        if why := fitting_violation(parts, len(b)):
            raise RigError(why)
        return parts_body(parts)
    return None
