"""Stage registry, dependency order, content-addressed cache with atomic entries.

A stage declares once, in ``@stage(reads=...)``, the config it reads: whole groups (``"rig"``) or single keys
(``"workspace.floor"``). The engine hands the stage exactly that (:func:`view`; reading anything else is an
error) and keys its cache on exactly that, less the ``setting()`` fields that cannot change an output (threads,
block sizes; :mod:`pipeline.engine.fields`).

A cache entry ``<cache>/<stage>/<key>/`` holds a stage's artifacts plus ``manifest.json`` with a SHA-256
digest of every file. The key hashes the stage name, its config view, the top-level seed, its
upstream keys, the source of the stage module and every project module it imports, and the content of
every input file its config names (plus its paper table ``data/paper/<stage>.csv``). Entries are
built in a temporary directory and renamed into place when complete, under a file lock per key.
"""
from __future__ import annotations

import ast
import dataclasses
import errno
import functools
import graphlib
import hashlib
import importlib
import json
import logging
import os
import shutil
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from filelock import FileLock
from omegaconf import DictConfig, OmegaConf

from pipeline import schemas
from pipeline.engine import config as configs
from pipeline.engine import interrupt
from pipeline.engine.artifacts import ROOT, StageContext, dump_json, load_json
from pipeline.engine.keys import walk
from pipeline.errors import ConfigError, DataError, PipelineError

__all__ = ["Stage", "StageContext", "stage", "registry", "plan", "run_stages", "view"]
log = logging.getLogger(__name__)
MANIFEST = "manifest.json"


@dataclass(frozen=True)
class Stage:
    """A registered stage: what it reads (dotted config paths: a group or one key of it), what it needs, and
    where its ``run(ctx) -> metrics`` lives."""

    name: str
    reads: tuple[str, ...]
    needs: tuple[str, ...]
    module: str
    function: str = "run"
    cached: bool = True
    last: bool = False
    on_request: bool = False
    needs_if: tuple[tuple[str, str], ...] = ()
    reads_if: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        """``needs_if`` and ``reads_if`` as the decorator writes them (a dict, or None) become sorted
        (upstream or dotted path, condition) pairs."""
        for name in ("needs_if", "reads_if"):
            if not isinstance(getattr(self, name), tuple):
                object.__setattr__(self, name, tuple(sorted((getattr(self, name) or {}).items())))

    def run(self, ctx: StageContext) -> dict[str, Any]:
        """Import the stage's module (only a stage that runs is imported) and call its function."""
        return getattr(importlib.import_module(self.module), self.function)(ctx)


def stage(name: str, reads: tuple[str, ...] = (), needs: tuple[str, ...] = (), *, cached: bool = True,
          last: bool = False, on_request: bool = False,
          needs_if: dict[str, str] | None = None,
          reads_if: dict[str, str] | None = None) -> Callable[[Callable[[StageContext], dict[str, Any]]],
                                                             Callable[..., Any]]:
    """Mark ``run(ctx) -> metrics`` as stage ``name`` (literal arguments: :func:`registry` reads them from the
    source). ``last`` stages run after all others; ``on_request`` stages (long studies) run only when named in
    ``stages``, not in the default "all"; ``needs_if`` {upstream: "dotted.key=value"} adds an upstream stage, and
    ``reads_if`` {dotted path: "dotted.key=value"} a read, only when the composed config has that value
    (:func:`resolve`: e.g. the trajectory reads the ship only for ``trajectory.kind=ship_bem``)."""
    return lambda fn: fn


def registry() -> dict[str, Stage]:
    """Every ``@stage(...)`` of the ``stages`` package, read from the modules' source without importing them
    (importing all ten took ~2 s of each process's start: a SLURM job, a sweep)."""
    found: dict[str, Stage] = {}
    for path in sorted((ROOT / "stages").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                continue
            for dec in node.decorator_list:
                if isinstance(dec, ast.Call) and isinstance(dec.func, ast.Name) and dec.func.id == "stage":
                    name, *rest = (ast.literal_eval(a) for a in dec.args)
                    kw = dict(zip(("reads", "needs"), rest, strict=False), **{k.arg: ast.literal_eval(k.value)
                                                                for k in dec.keywords if k.arg})
                    found[name] = Stage(name, tuple(kw.pop("reads", ())), tuple(kw.pop("needs", ())),
                                        f"stages.{path.stem}", node.name, **kw)
    return dict(sorted(found.items()))


def resolve(known: dict[str, Stage], cfg: DictConfig) -> dict[str, Stage]:
    """Each stage's ``needs`` and ``reads`` plus those of its ``needs_if`` and ``reads_if`` whose condition
    ``dotted.key=value`` holds in ``cfg`` (compared as text)."""
    def holding(pairs: tuple[tuple[str, str], ...]) -> tuple[str, ...]:
        return tuple(what for what, cond in pairs
                     if str(OmegaConf.select(cfg, cond.split("=", 1)[0])) == cond.split("=", 1)[1])

    return {name: dataclasses.replace(st, needs=st.needs + holding(st.needs_if),
                                      reads=st.reads + holding(st.reads_if), needs_if=(), reads_if=())
            for name, st in known.items()}


def plan(requested: list[str], known: dict[str, Stage]) -> list[Stage]:
    """The requested stages (all but the ``on_request`` ones if empty) plus their upstream closure, in dependency
    order."""
    for name in requested:
        if name not in known:
            raise ConfigError(f"stages: unknown stage {name!r}; known stages: {', '.join(known)}")
    wanted: set[str] = set()

    def pull(name: str) -> None:
        if name not in wanted:
            wanted.add(name)
            for up in known[name].needs:
                pull(up)

    for name in requested or [n for n, s in known.items() if not s.on_request]:
        pull(name)
    wanted |= {n for n, s in known.items() if s.last}
    first = sorted(n for n in wanted if not known[n].last)
    graph = {n: set(known[n].needs) & wanted for n in first}
    graph.update({n: set(first) for n in wanted if known[n].last})   # ``last`` stages after all others
    sorter = graphlib.TopologicalSorter(graph)
    try:
        sorter.prepare()
    except graphlib.CycleError as exc:
        raise ConfigError(f"stages: dependency cycle among {sorted(set(exc.args[1]))}") from None
    order: list[Stage] = []
    ready: set[str] = set()
    while sorter.is_active():
        ready |= set(sorter.get_ready())
        name = min(ready)                    # the alphabetically first ready stage: a stable order
        ready.discard(name)
        order.append(known[name])
        sorter.done(name)
    return order


# --- cache keys -----------------------------------------------------------------------------------
def _module_file(name: str) -> Path | None:
    """The source file of project module ``name`` (``pipeline.*``, ``stages.*``), found on disk without importing
    it (``from pkg.mod import Name``: Name is no module, None)."""
    base = ROOT.joinpath(*name.split("."))
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _imports(path: Path) -> frozenset[str]:
    return _imports_in(path.read_text())


@functools.cache
def _imports_in(source: str) -> frozenset[str]:
    """The project modules a source imports (memoised on the source text: a sweep's jobs and the stages of one
    run digest the same files again)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{a.name}" for a in node.names)
    return frozenset(n for n in names if n.split(".")[0] in ("pipeline", "stages"))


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


def data_files(st: Stage, config: dict[str, Any]) -> list[Path]:
    """Input files a stage depends on: every config string naming an existing file, its paper table and its
    seed tables (``data/paper/<stage>.csv``, ``data/paper/<stage>_*.csv``)."""
    found: set[Path] = set()

    def walk(node: Any) -> None:
        if isinstance(node, dict):
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)
        elif isinstance(node, str) and node and len(node) < 4096:
            path = Path(node) if Path(node).is_absolute() else ROOT / node
            if path.is_file():
                found.add(path.resolve())

    walk(config)
    paper = ROOT / "data" / "paper"
    found.update(p for p in (paper / f"{st.name}.csv", *paper.glob(f"{st.name}_*.csv")) if p.is_file())
    return sorted(found)


def _subtrees(cfg: DictConfig, reads: tuple[str, ...]) -> dict[str, Any]:
    """The resolved values at the dotted paths ``reads``, nested as in ``cfg`` (absent groups left out)."""
    out: dict[str, Any] = {}
    for path in reads:
        group = path.split(".")[0]
        if group not in cfg:
            continue
        value = walk(cfg, path)
        value = OmegaConf.to_container(value, resolve=True) if OmegaConf.is_config(value) else value
        *parents, leaf = path.split(".")
        node = out
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return out


class StageConfig:
    """What a stage sees of the config (:func:`view`): ``cfg.<group>`` is the group's typed object when the stage
    reads a whole typed group (e.g. ``cfg.controller``, a :class:`pipeline.control.config.Mpc`; ``cfg.rig``, the
    run's :class:`pipeline.rig.Rig`), else a read-only DictConfig of what it reads; anything else raises.
    ``plain``: the same as plain containers (e.g. ``plain["rig"]``, the rig's config)."""

    def __init__(self, stage: str, groups: dict[str, Any], plain: dict[str, Any]) -> None:
        self._stage, self._groups, self.plain = stage, groups, plain

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self._groups[name]
        except KeyError:
            raise undeclared(name, self._stage) from None

    def __contains__(self, name: str) -> bool:
        return name in self._groups

    def __iter__(self) -> Any:
        return iter(self._groups)


def view(cfg: DictConfig, st: Stage) -> StageConfig:
    """What stage ``st`` sees of the config: its ``reads`` and the top-level ``seed``; reading any other key raises
    (a stage cannot read what its cache key does not cover)."""
    plain = {**_subtrees(cfg, st.reads), **({"seed": cfg.seed} if "seed" in cfg else {})}
    node = OmegaConf.create(plain)
    OmegaConf.set_struct(node, True)
    OmegaConf.set_readonly(node, True)
    groups: dict[str, Any] = {str(k): node[k] for k in node}
    for group in set(plain) - {"seed"}:              # typed groups as their objects
        module = configs.module_of(group)
        if group in st.reads and module is not None and hasattr(module, "build"):   # the rig: its Rig
            groups[group] = module.build(plain[group])
        elif module is not None and schemas.typed(module):
            obj = configs.typed(group, cfg[group])
            groups[group] = obj if group in st.reads else _partial(obj, group, st)
    return StageConfig(st.name, groups, plain)


def undeclared(key: str, stage: str) -> ConfigError:
    """The one-line error of a stage reading ``key`` that its ``@stage(reads=...)`` (so its cache key) leaves out."""
    return ConfigError(f"{key}: stage {stage!r} reads it but does not declare it in @stage(reads=...)")


class Unread:
    """A field of a typed group that the stage does not declare: any use of it raises :func:`undeclared`."""

    def __init__(self, key: str, stage: str) -> None:
        self._error = undeclared(key, stage)

    def __getattr__(self, name: str) -> Any:
        raise self._error

    def _raise(self, *_: Any) -> Any:
        raise self._error

    def __deepcopy__(self, memo: dict[int, Any]) -> Unread:   # dataclasses.asdict copies it: the use raises
        return self

    __bool__ = __float__ = __int__ = __index__ = __iter__ = __len__ = __getitem__ = __eq__ = __lt__ = __gt__ = _raise
    __le__ = __ge__ = __add__ = __radd__ = __sub__ = __rsub__ = __mul__ = __rmul__ = __truediv__ = __format__ = _raise
    __hash__ = None  # type: ignore[assignment]   # unhashable, as any use


def _partial(obj: Any, group: str, st: Stage) -> Any:
    """The typed object of a group the stage reads field by field (``landing.mass_kg``): its undeclared fields
    :class:`Unread`, so that its methods run on what the stage's key covers and fail on anything else."""
    read = {p.split(".")[1] for p in st.reads if p.startswith(f"{group}.")}
    deep = [p for p in st.reads if p.startswith(f"{group}.") and p.count(".") > 1]
    if deep:
        raise ConfigError(f"{deep[0]}: stage {st.name!r} declares a key below a field of the typed group {group!r}; "
                          f"declare the field ({group}.{deep[0].split('.')[1]})")
    for f in dataclasses.fields(obj):     # obj is the view's own (built for it): set its unread fields in place
        if f.name not in read:
            object.__setattr__(obj, f.name, Unread(f"{group}.{f.name}", st.name))
    return obj


@functools.cache
def unkeyed() -> frozenset[str]:
    """Dotted paths of every group's ``setting()`` fields: handed to the stages, keying none."""
    from pipeline.engine.fields import unkeyed as of

    return frozenset().union(*(of(cls, m.GROUP) for m in schemas.modules() for cls in schemas.schemas(m).values()))


def _drop(tree: dict[str, Any], paths: frozenset[str], prefix: str = "") -> dict[str, Any]:
    out = {}
    for k, v in tree.items():
        path = f"{prefix}{k}"
        if path not in paths:
            out[k] = _drop(v, paths, f"{path}.") if isinstance(v, dict) else v
    return out


def keyed_config(st: Stage, cfg: DictConfig) -> dict[str, Any]:
    """The part of the stage's view its cache key hashes: the view less the ``setting()`` fields."""
    return _drop(_subtrees(cfg, st.reads), unkeyed())


def cache_key(st: Stage, cfg: DictConfig, upstream: dict[str, str]) -> str:
    """Hash of the stage's keyed config (:func:`keyed_config`), seed, upstream keys, code and input files."""
    config = keyed_config(st, cfg)
    payload = {"stage": st.name, "seed": cfg.seed, "config": config, "upstream": upstream,
               "code": code_digest(st.module), "data": {str(p): _sha256(p) for p in data_files(st, config)}}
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
    if not entry.is_dir():
        return "not a directory"
    try:
        manifest = load_json(entry / MANIFEST)
        files = manifest["files"]
    except (DataError, KeyError, TypeError) as exc:
        return f"unreadable manifest ({exc})"
    if not isinstance(files, dict) or not all(isinstance(d, str) for d in files.values()):
        return "unreadable manifest (no file digests)"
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
    dump_json(metrics, tmp / "metrics.json", label=f"{st.name}/metrics.json")
    files = {p.relative_to(tmp).as_posix(): _sha256(p) for p in sorted(tmp.rglob("*")) if p.is_file()}
    dump_json({"stage": st.name, "key": key, "seconds": round(seconds, 3), "figures": figures, "files": files},
              tmp / MANIFEST)


def _compute(st: Stage, cfg: DictConfig, inputs: dict[str, Path], out: Path, key: str) -> None:
    ctx = StageContext(name=st.name, cfg=view(cfg, st), out=out, inputs=inputs)
    start = time.perf_counter()
    metrics = st.run(ctx)
    _seal(out, st, key, metrics, ctx.figures, time.perf_counter() - start)


WRITE_ERRORS = {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM, errno.EFBIG, errno.ENOTDIR,
                errno.EEXIST, errno.EIO}


def write_error(exc: OSError, where: Path) -> PipelineError:
    """An OSError while building or copying an entry as one line naming the path."""
    path = exc.filename or where
    reason = exc.strerror or str(exc)
    if exc.errno in WRITE_ERRORS or exc.errno is None:
        return PipelineError(f"{path}: cannot write ({reason}); check free space and permissions")
    return PipelineError(f"{path}: {reason}")


def _scratch(home: Path, name: str) -> Path:
    """A fresh temporary name ``.tmp-<name>-<pid>-<random>`` beside the final one."""
    return home / f".tmp-{name}-{os.getpid()}-{uuid.uuid4().hex[:8]}"


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


def _replace(src: Path, dst: Path) -> None:
    """Rename ``src`` to ``dst`` atomically; an old ``dst`` is first renamed aside (as a scratch name), then removed,
    so that ``dst`` is at every moment either the old or the new one, never a partial one."""
    old = None
    if dst.exists() or dst.is_symlink():
        old = _scratch(dst.parent, dst.name)
        os.replace(dst, old)
    os.replace(src, dst)
    if old is not None:
        _remove(old)


def _clear_stale(home: Path, key: str, stage: str) -> None:
    """Remove scratch directories of ``key`` left by a killed process (call with the key's lock held: while it
    is held nobody else builds ``key``, so every scratch of it is stale)."""
    for stale in sorted(home.glob(f".tmp-{key}-*")):
        log.warning("[%s] removing %s, left by an interrupted run", stage, stale)
        _remove(stale)


def copy_entry(entry: Path, target: Path) -> None:
    """Copy a sealed entry to ``target`` (a run directory's ``<stage>/``) via a scratch copy and a rename."""
    part = _scratch(target.parent, target.name)
    try:
        shutil.copytree(entry, part)
        _replace(part, target)
    finally:
        _remove(part)


def materialise(st: Stage, cfg: DictConfig, inputs: dict[str, Path], cache: Path, key: str,
                force: bool, copy_to: Path | None = None) -> tuple[Path, bool]:
    """Return the entry directory for ``key`` and whether it was a cache hit, computing it if needed.

    Everything happens under the key's file lock, including the copy to ``copy_to``: a concurrent
    ``rerun`` of the same key cannot replace the entry while it is being read.
    """
    home = cache / st.name
    entry = home / key
    try:
        home.mkdir(parents=True, exist_ok=True)
        lock = FileLock(str(home / f"{key}.lock"))
        lock.acquire()
    except OSError as exc:
        raise write_error(exc, home) from None
    try:
        _clear_stale(home, key, st.name)
        hit = False
        if (entry.exists() or entry.is_symlink()) and not force:
            problem = entry_problem(entry)
            hit = problem is None
            if not hit:
                log.warning("[%s] cache entry %s discarded: %s; recomputing", st.name, entry, problem)
        if not hit:
            tmp = _scratch(home, key)
            try:
                tmp.mkdir()
                _compute(st, cfg, inputs, tmp, key)
                interrupt.check()  # a Ctrl-C a C extension swallowed mid-stage: the result is not cached
                _replace(tmp, entry)
            except OSError as exc:
                raise write_error(exc, entry) from None
            finally:
                _remove(tmp)
        if copy_to is not None:
            try:
                copy_entry(entry, copy_to)
            except OSError as exc:
                raise write_error(exc, copy_to) from None
    finally:
        lock.release()
    return entry, hit


def run_stages(cfg: DictConfig, run_dir: Path, record: dict[str, Any]) -> list[dict[str, Any]]:
    """Run the planned stages for ``cfg``, copy each result into ``run_dir/<stage>``; return the records.

    ``run_dir/run.json`` is ``record`` plus the per-stage records, rewritten after every stage, so a
    ``last`` stage (the report) sees the status and timing of all before it.
    """
    known = resolve(registry(), cfg)
    order = plan(list(cfg.stages), known)
    for name in cfg.rerun:
        if name not in known:
            raise ConfigError(f"rerun: unknown stage {name!r}; known stages: {', '.join(known)}")
    cache = Path(cfg.cache.dir)
    cache = cache if cache.is_absolute() else ROOT / cache
    keys: dict[str, str] = {}
    inputs: dict[str, Path] = {}
    records: list[dict[str, Any]] = []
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
                _, hit = materialise(st, cfg, {n: inputs[n] for n in st.needs}, cache, key,
                                     force=st.name in cfg.rerun, copy_to=target)
            else:
                hit = False
                target.mkdir(parents=True, exist_ok=True)
                _compute(st, cfg, dict(inputs), target, key)
        except OSError as exc:
            raise write_error(exc, run_dir) from None
        inputs[st.name] = target
        seconds = time.perf_counter() - start
        log.info("[%d/%d] %s: %s in %.2f s", i, len(order), st.name, "cached" if hit else "computed", seconds)
        records.append({"stage": st.name, "key": key, "cached": hit, "seconds": round(seconds, 3)})
        dump_json({**record, "stages": records}, run_dir / "run.json")
    return records
