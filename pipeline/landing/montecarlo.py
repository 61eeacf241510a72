"""The Monte Carlo over seas: sea seeds ``landing.seed + i``, i < ``landing.landings``, one worker process per core
(``landing.processes``, forked), each sea's policies together (pipeline.landing.experiment.run_sea); the
forecasters compared first on the ``forecast.compare_seas`` first seas; per-policy summaries."""
from __future__ import annotations

import logging
import multiprocessing as mp
import time
from dataclasses import asdict, replace
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from pipeline.landing.experiment import (
    Deck_,
    Outcome,
    Setup,
    Worker,
    calibration_errors,
    forecast_errors,
    horizon,
    run_sea,
    sea_deck,
)
from pipeline.landing.forecast import calibration
from pipeline.rig.kinematics import wrap_angle

log = logging.getLogger(__name__)
_WORKER: Worker | None = None


def _init(setup: Setup) -> None:
    global _WORKER
    threadpool_limits(1)      # one BLAS thread per worker: the small matrices of a frame gain nothing from more
    _WORKER = Worker(setup)


def _row(seed: int, o: Outcome, cause: str | None) -> dict[str, Any]:
    d = {k: v for k, v in asdict(o).items() if k not in ("forecast", "post", "est_err_deg", "failed")}
    return {"seed": seed, **d, "success": o.success, "failed": ",".join(o.failed), "cause": cause or "",
            "est_err_roll_deg": float(o.est_err_deg[0]), "est_err_pitch_deg": float(o.est_err_deg[1])}


def _sea(args: tuple[int, bool, frozenset[int]]) -> dict[str, Any]:
    seed, detail, keep = args
    w = _WORKER
    assert w is not None
    d, stream, outs, causes = run_sea(w, seed, keep)
    n = stream.done
    errors = {name: wrap_angle(e[:n, :2] - stream.true_rpy[:n, :2]) for name, e in
              (("estimator", stream.est), ("pnp", stream.pnp))}
    res: dict[str, Any] = {"rows": [_row(seed, o, causes.get(p)) for p, o in outs.items()], "errors": errors,
                           "deck": _deck(w, d)}
    if detail:
        res["detail"] = {"seed": seed, "t": d.t, "x": d.x, "ref_pose": d.ref.pose, "tau": d.tau, "noise": d.noise,
                         "centre": d.centre, "frames_t": stream.t[:stream.done], "est": stream.est[:stream.done],
                         "frame_times": stream.t, "horizon_s": horizon(w.s) / w.s.camera.rate_hz,
                         "true": stream.true_rpy, "images": stream.images, "views": stream.views,
                         "outcomes": {p: {"t_decide": o.t_decide, "t_contact": o.t_contact, "forecast": o.forecast,
                                          "success": o.success,
                                          "post": None if o.post is None else (o.post.t, o.post.x, o.post.tau,
                                                                                o.post.idx)}
                                      for p, o in outs.items()}}
    return res


def _deck(w: Worker, d: Any) -> np.ndarray:
    """Over the hover (hover.start_s to the wait's end): the tracked deck's roll, pitch about home, the reference's,
    and the tracking error (rad), (N, 6)."""
    h = w.s.landing.hover
    k = (d.t >= h.start_s - 1e-9) & (d.t <= h.start_s + h.max_wait_s + 1e-9)
    home = np.asarray(w.s.rig.home_rpy, float)[:2]
    return np.hstack([wrap_angle(d.x[k, 3:5] - home), wrap_angle(d.ref.pose[k, 3:5] - home),
                      wrap_angle(d.x[k, 3:5] - d.ref.pose[k, 3:5])])


def deck_motion(decks: list[np.ndarray]) -> dict[str, Any]:
    """RMS (deg) over every sea's hover of the tracked deck's roll and pitch, the reference's, the tracking error."""
    rms = np.degrees(np.sqrt(np.mean(np.vstack(decks) ** 2, axis=0)))
    return {name: {"roll_rms_deg": float(rms[2 * i]), "pitch_rms_deg": float(rms[2 * i + 1])}
            for i, name in enumerate(("tracked", "reference", "tracking_error"))}


def _errors(seed: int) -> tuple[dict[str, np.ndarray], Deck_]:
    assert _WORKER is not None
    d = sea_deck(_WORKER, seed)
    return forecast_errors(_WORKER, d), d


def _map(setup: Setup, fn: Any, items: list, processes: int, what: str) -> list:
    """fn over items (in order) on ``processes`` forked workers, a progress line per finished item."""
    start, out = time.perf_counter(), []

    def done(result: Any) -> None:
        out.append(result)
        log.info("[landing] %s: %d/%d seas, %.0f s", what, len(out), len(items), time.perf_counter() - start)

    if processes <= 1 or len(items) <= 1:
        with threadpool_limits(1):
            _init(setup)
            for i in items:
                done(fn(i))
        return out
    with mp.get_context("fork").Pool(min(processes, len(items)), initializer=_init, initargs=(setup,)) as pool:
        for result in pool.imap(fn, items, chunksize=1):
            done(result)
    return out


def compare_forecasts(setup: Setup, seeds: list[int], processes: int) -> tuple[Setup, dict[str, Any]]:
    """RMS forecast error (deg) over the descent time of ``ar`` and ``spectral`` on the full hovers of ``seeds``,
    and the camera estimate's RMS error; ``pick``: the smaller total. The setup returned holds the seas' tracked
    decks (Setup.tracked: their landings and calibration do not track them again)."""
    res = _map(setup, _errors, seeds, processes, "forecasters compared")
    errs = [e for e, _ in res]
    out: dict[str, Any] = {"seas": len(seeds)}
    for kind in ("ar", "spectral", "estimate"):
        e = np.vstack([x[kind] for x in errs])
        ok = np.all(np.isfinite(e), axis=1)
        rms = np.degrees(np.sqrt(np.mean(e[ok] ** 2, axis=0))).tolist() if ok.any() else [None, None]
        out[kind] = {"roll_rms_deg": rms[0], "pitch_rms_deg": rms[1], "frames": int(ok.sum())}
    # compared on the frames where both forecasters have a forecast (the AR model needs its history first)
    both = [np.all(np.isfinite(x["ar"]), axis=1) & np.all(np.isfinite(x["spectral"]), axis=1) for x in errs]
    for kind in ("ar", "spectral"):
        e = np.vstack([x[kind][b] for x, b in zip(errs, both, strict=True)])
        out[kind]["common_rms_deg"] = float(np.degrees(np.sqrt(np.mean(e ** 2)))) if len(e) else None
    a, s = out["ar"]["common_rms_deg"], out["spectral"]["common_rms_deg"]
    out["pick"] = "ar" if (a is not None and s is not None and a < s) else "spectral"
    return replace(setup, tracked={**setup.tracked, **{d.seed: d for _, d in res}}), out


def _calib(seed: int) -> np.ndarray:
    assert _WORKER is not None
    return calibration_errors(_WORKER, seed)


def calibrate(setup: Setup, seeds: list[int], held_out: list[int], processes: int) -> tuple[Setup, dict[str, Any]]:
    """The forecast covariance's scale per angle and horizon (forecast.calibration) measured on ``seeds`` (seas
    outside the landings), and the normalised errors' RMS per angle before and after it on those and on the
    ``held_out`` seas."""
    s0 = replace(setup, scale=None)
    z = _map(s0, _calib, seeds + held_out, processes, "forecast calibration")
    scale = calibration(np.concatenate(z[:len(seeds)]))
    z_after = _map(replace(s0, scale=scale), _calib, held_out, processes, "calibration held out")
    rms = lambda zz: np.sqrt(np.nanmean(np.concatenate(zz) ** 2, axis=(0, 2))).tolist()  # noqa: E731
    return replace(setup, scale=scale), {
        "seeds": seeds, "held_out_seeds": held_out, "scale_min": scale.min(axis=1).tolist(),
        "scale_max": scale.max(axis=1).tolist(), "normalised_rms_before": rms(z[:len(seeds)]),
        "held_out_normalised_rms_before": rms(z[len(seeds):]), "held_out_normalised_rms_after": rms(z_after)}


def run(setup: Setup, processes: int) -> tuple[list[dict[str, Any]], dict[str, Any], dict[str, Any], dict[str, Any]]:
    """Every sea (parallel): the per-landing rows, the first sea's detail (timeline, MCAP), the RMS error of
    the estimator and of landing.pnp on every rendered frame (estimation_errors) and the deck's motion
    (deck_motion)."""
    L = setup.landing
    seeds = [L.seed + i for i in range(L.landings)]
    keep = frozenset(range(0, 5 * L.output.mcap_frames, 5))
    res = _map(setup, _sea, [(s, i == 0, keep if i == 0 else frozenset()) for i, s in enumerate(seeds)], processes,
               "landings")
    rows = [r for x in res for r in x["rows"]]
    return (rows, res[0]["detail"], estimation_errors([x["errors"] for x in res], L.estimator, L.pnp),
            deck_motion([x["deck"] for x in res]))


def estimation_errors(errors: list[dict[str, np.ndarray]], estimator: str, pnp: str) -> dict[str, Any]:
    """RMS roll and pitch error (deg) of the estimator and the PnP alternative over the frames both gave an
    estimate on (a frame either declined is left out of both; with ``pnp`` none, the estimator's frames), the frames
    each declined."""
    est = np.vstack([e["estimator"] for e in errors])
    alt = np.vstack([e["pnp"] for e in errors])
    ok_e, ok_p = np.all(np.isfinite(est), axis=1), np.all(np.isfinite(alt), axis=1)
    both = ok_e & ok_p if pnp != "none" else ok_e     # no PnP run: its frames are all NaN, the estimator's alone
    out: dict[str, Any] = {"frames": len(est), "common_frames": int(both.sum())}
    for name, e, ok in ((estimator, est, ok_e), (pnp, alt, ok_p)):
        if name == "none":
            continue
        rms = np.degrees(np.sqrt(np.mean(e[both] ** 2, axis=0))) if both.any() else [None, None]
        out[name] = {
            "roll_rms_deg": None if rms[0] is None else float(rms[0]),
            "pitch_rms_deg": None if rms[1] is None else float(rms[1]), "declined_frames": int((~ok).sum())}
    return out


def with_forecast(setup: Setup, kind: str) -> Setup:
    return replace(setup, forecast=kind)
