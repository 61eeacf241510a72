"""Stage registry, dependency order, content-addressed cache with atomic entries.

A cache entry ``<cache>/<stage>/<key>/`` holds a stage's artifacts plus ``manifest.json`` with a SHA-256
digest of every file. The key hashes the stage name, its config subtrees, the top-level seed, its
upstream keys and the source of the stage module and every project module it imports. Entries are
built in a temporary directory and renamed into place when complete, under a file lock per key.
"""
from __future__ import annotations

import ast
import hashlib
import importlib
import importlib.util
import json
import logging
import os
import pkgutil
import shutil
import sys
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from filelock import FileLock
from omegaconf import DictConfig, OmegaConf

from pipeline.artifacts import ROOT, StageContext, dump_json, load_json
from pipeline.errors import ConfigError, DataError, PipelineError

__all__ = ["Stage", "StageContext", "stage", "registry", "plan", "run_stages"]
log = logging.getLogger(__name__)
MANIFEST = "manifest.json"


@dataclass(frozen=True)
class Stage:
    """A registered stage: what it reads, what it needs, and the function that runs it."""

    name: str
    reads: tuple[str, ...]
    needs: tuple[str, ...]
    run: Callable[[StageContext], dict[str, Any]]
    module: str
    cached: bool = True
    last: bool = False


_REGISTRY: dict[str, Stage] = {}


def stage(name: str, reads: tuple[str, ...] = (), needs: tuple[str, ...] = (), *, cached: bool = True,
          last: bool = False) -> Callable[[Callable[[StageContext], dict[str, Any]]], Callable[..., Any]]:
    """Register ``run(ctx) -> metrics`` as stage ``name``. ``last`` stages run after all others."""
    def register(fn: Callable[[StageContext], dict[str, Any]]) -> Callable[..., Any]:
        _REGISTRY[name] = Stage(name, tuple(reads), tuple(needs), fn, fn.__module__, cached, last)
        return fn
    return register


def registry() -> dict[str, Stage]:
    """Every stage in the ``stages`` package (imported on first use)."""
    import stages

    for info in pkgutil.iter_modules(stages.__path__):
        importlib.import_module(f"stages.{info.name}")
    return dict(sorted(_REGISTRY.items()))


def plan(requested: list[str], known: dict[str, Stage]) -> list[Stage]:
    """The requested stages (all if empty) plus their upstream closure, in dependency order."""
    for name in requested:
        if name not in known:
            raise ConfigError(f"stages: unknown stage {name!r}; known stages: {', '.join(known)}")
    wanted: set[str] = set()

    def pull(name: str) -> None:
        if name not in wanted:
            wanted.add(name)
            for up in known[name].needs:
                pull(up)

    for name in requested or [n for n, s in known.items()]:
        pull(name)
    wanted |= {n for n, s in known.items() if s.last}
    order: list[Stage] = []
    done: set[str] = set()
    while len(order) < len(wanted):
        ready = [n for n in sorted(wanted - done)
                 if set(known[n].needs) <= done and (not known[n].last or not (wanted - done - {n}))]
        if not ready:
            raise ConfigError(f"stages: dependency cycle among {sorted(wanted - done)}")
        order.append(known[ready[0]])
        done.add(ready[0])
    return order


# --- cache keys -----------------------------------------------------------------------------------
def _module_file(name: str) -> Path | None:
    try:
        spec = importlib.util.find_spec(name)
    except (ModuleNotFoundError, ValueError):  # ``from pkg.mod import Name``: Name is no module
        return None
    if spec is None or spec.origin is None or not spec.origin.endswith(".py"):
        return None
    path = Path(spec.origin).resolve()
    return path if ROOT in path.parents else None


def _imports(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{a.name}" for a in node.names)
    return {n for n in names if n.split(".")[0] in ("pipeline", "stages")}


def code_digest(module: str) -> str:
    """SHA-256 over the source of ``module`` and every project module it imports, transitively."""
    seen: dict[str, Path] = {}
    todo = [module]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        path = _module_file(name)
        if path is None:
            continue
        seen[name] = path
        todo.extend(_imports(path))
        parent = name.rpartition(".")[0]
        if parent:
            todo.append(parent)
    digest = hashlib.sha256()
    for name in sorted(seen):
        digest.update(name.encode() + b"\0" + seen[name].read_bytes())
    return digest.hexdigest()


def cache_key(st: Stage, cfg: DictConfig, upstream: dict[str, str]) -> str:
    config = {group: OmegaConf.to_container(cfg[group], resolve=True) for group in st.reads if group in cfg}
    payload = {"stage": st.name, "seed": cfg.seed, "config": config, "upstream": upstream,
               "code": code_digest(st.module)}
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()[:20]


# --- cache entries --------------------------------------------------------------------------------
def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def entry_problem(entry: Path) -> str | None:
    """Why a cache entry cannot be trusted (missing/extra/changed file), or None if it is intact."""
    try:
        manifest = load_json(entry / MANIFEST)
        files = manifest["files"]
    except (DataError, KeyError, TypeError) as exc:
        return f"unreadable manifest ({exc})"
    present = {p.relative_to(entry).as_posix() for p in entry.rglob("*") if p.is_file()} - {MANIFEST}
    if missing := sorted(set(files) - present):
        return f"missing file {missing[0]}"
    if extra := sorted(present - set(files)):
        return f"unexpected file {extra[0]}"
    for rel, digest in files.items():
        if _sha256(entry / rel) != digest:
            return f"file {rel} does not match its digest"
    return None


def _seal(tmp: Path, st: Stage, key: str, metrics: dict[str, Any], figures: list[dict[str, str]],
          seconds: float) -> None:
    dump_json(metrics, tmp / "metrics.json")
    files = {p.relative_to(tmp).as_posix(): _sha256(p) for p in sorted(tmp.rglob("*")) if p.is_file()}
    dump_json({"stage": st.name, "key": key, "seconds": round(seconds, 3), "figures": figures, "files": files},
              tmp / MANIFEST)


def _compute(st: Stage, cfg: DictConfig, inputs: dict[str, Path], out: Path, key: str) -> None:
    ctx = StageContext(name=st.name, cfg=cfg, out=out, inputs=inputs)
    start = time.perf_counter()
    metrics = st.run(ctx)
    _seal(out, st, key, metrics, ctx.figures, time.perf_counter() - start)


def materialise(st: Stage, cfg: DictConfig, inputs: dict[str, Path], cache: Path, key: str,
                force: bool) -> tuple[Path, bool]:
    """Return the entry directory for ``key`` and whether it was a cache hit, computing it if needed."""
    home = cache / st.name
    home.mkdir(parents=True, exist_ok=True)
    entry = home / key
    with FileLock(str(home / f"{key}.lock")):
        if entry.exists() and not force:
            problem = entry_problem(entry)
            if problem is None:
                return entry, True
            log.warning("[%s] cache entry %s discarded: %s; recomputing", st.name, entry, problem)
        tmp = home / f".tmp-{key}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
        tmp.mkdir()
        try:
            _compute(st, cfg, inputs, tmp, key)
            if entry.exists():
                shutil.rmtree(entry)
            os.replace(tmp, entry)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    return entry, False


def run_stages(cfg: DictConfig, run_dir: Path, record: dict[str, Any]) -> list[dict[str, Any]]:
    """Run the planned stages for ``cfg``, copy each result into ``run_dir/<stage>``; return the records.

    ``run_dir/run.json`` is ``record`` plus the per-stage records, rewritten after every stage, so a
    ``last`` stage (the report) sees the status and timing of all before it.
    """
    known = registry()
    order = plan(list(cfg.stages), known)
    for name in cfg.rerun:
        if name not in known:
            raise ConfigError(f"rerun: unknown stage {name!r}; known stages: {', '.join(known)}")
    cache = Path(cfg.cache.dir)
    cache = cache if cache.is_absolute() else ROOT / cache
    keys: dict[str, str] = {}
    inputs: dict[str, Path] = {}
    records = []
    for i, st in enumerate(order, 1):
        start = time.perf_counter()
        upstream = {n: keys[n] for n in st.needs}
        keys[st.name] = key = cache_key(st, cfg, upstream)
        log.info("[%d/%d] %s: %s", i, len(order), st.name, "starting" if not st.cached else f"key {key}")
        target = run_dir / st.name
        if st.last:
            dump_json({**record, "stages": records}, run_dir / "run.json")
        try:
            if st.cached:
                entry, hit = materialise(st, cfg, {n: inputs[n] for n in st.needs}, cache, key,
                                         force=st.name in cfg.rerun)
                if target.exists():
                    shutil.rmtree(target)
                shutil.copytree(entry, target)
            else:
                hit = False
                target.mkdir(parents=True, exist_ok=True)
                _compute(st, cfg, dict(inputs), target, key)
        except OSError as exc:
            raise PipelineError(f"{exc.filename or run_dir}: cannot write ({exc.strerror}); "
                                "check free space and permissions") from None
        inputs[st.name] = target
        seconds = time.perf_counter() - start
        log.info("[%d/%d] %s: %s in %.2f s", i, len(order), st.name, "cached" if hit else "computed", seconds)
        records.append({"stage": st.name, "key": key, "cached": hit, "seconds": round(seconds, 3)})
        dump_json({**record, "stages": records}, run_dir / "run.json")
    return records
