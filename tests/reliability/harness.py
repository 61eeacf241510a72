"""What the reliability tests share: a composable primary config, the in-process "CLI" and the real one.

Until every group of ``conf/config.yaml`` has its option file, the default config does not compose; the
tests then use a copy of it without the absent groups (``primary()``), through ``--config-dir`` /
``--config-name`` on the real CLI. Once all groups exist this is ``conf/config.yaml`` itself.
"""
from __future__ import annotations

import atexit
import collections
import copy
import functools
import json
import os
import shutil
import subprocess
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

from hydra import compose, initialize_config_dir
from hydra._internal.config_loader_impl import ConfigLoaderImpl
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf

from pipeline.engine import config
from tests.helpers import main_in_process
from tests.helpers import one_error_line as error_line  # noqa: F401 - re-exported for the reliability tests
from pipeline.__main__ import user_error

ROOT = Path(__file__).resolve().parents[2]
CONF = ROOT / "conf"
SCALE = 20 if os.environ.get("HYPOTHESIS_PROFILE") == "long" else 1
"""Multiplier of every example budget of the suite (``HYPOTHESIS_PROFILE=long``)."""
STATS: collections.Counter[str] = collections.Counter()
"""Counts reported at the end of the session (tests/reliability/conftest.py)."""


# --- the primary config ---------------------------------------------------------------------------
@functools.cache
def _defaults() -> tuple[Any, ...]:
    """The defaults list of conf/config.yaml (read once: ``base`` asks for it on every fuzzed case)."""
    return tuple(OmegaConf.to_container(OmegaConf.load(CONF / "config.yaml"))["defaults"])  # type: ignore[index]


def _entry(item: Any) -> tuple[str, str | None] | None:
    if isinstance(item, dict) and len(item) == 1:
        ((group, option),) = item.items()
        return str(group), option
    return None


def absent_groups() -> list[str]:
    """Groups of the default config whose chosen option file does not exist (yet)."""
    out = []
    for item in _defaults():
        entry = _entry(item)
        if entry and entry[1] is not None and not (CONF / entry[0] / f"{entry[1]}.yaml").exists():
            out.append(entry[0])
    return out


@functools.cache
def default_options() -> dict[str, str]:
    """Group -> option chosen by the usable part of the default config (see ``primary``)."""
    skip = set(absent_groups()) | set(broken_groups())
    return {e[0]: e[1] for e in map(_entry, _defaults()) if e and e[1] is not None and e[0] not in skip}


@functools.cache
def _scratch_conf() -> Path:
    where = Path(tempfile.mkdtemp(prefix="reliability-conf-"))
    atexit.register(shutil.rmtree, where, True)
    return where


def _write_primary(name: str, keep: Any) -> None:
    """A copy of conf/config.yaml keeping the defaults entries for which ``keep(group)`` holds."""
    cfg = OmegaConf.to_container(OmegaConf.load(CONF / "config.yaml"))
    cfg["defaults"] = [d for d in cfg["defaults"] if not _entry(d) or keep(_entry(d)[0])]  # type: ignore
    cfg.setdefault("hydra", {})["searchpath"] = [f"file://{CONF}"]  # type: ignore[union-attr]
    OmegaConf.save(OmegaConf.create(cfg), _scratch_conf() / f"{name}.yaml")


@functools.cache
def broken_groups() -> dict[str, str]:
    """Groups whose default option does not compose or validate on its own (work in progress elsewhere):
    group -> the error. They are left out of the tests' primary config; the baseline test reports them. Writes
    each group's ``solo_<group>`` primary (``base`` composes them). When conf/config.yaml itself composes and
    validates, no group is broken: one compose instead of one per group."""
    absent = set(absent_groups())
    chosen = [e for e in map(_entry, _defaults()) if e and e[1] is not None and e[0] not in absent]
    for group, _ in chosen:
        _write_primary(f"solo_{group}", lambda g, group=group: g == group)
    out = {}
    config.register()
    GlobalHydra.instance().clear()
    if not absent:
        with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
            try:
                config.validate(compose("config"))
                return out
            except Exception:  # noqa: BLE001 - some group is unusable: find which, one at a time, below
                pass
        GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(_scratch_conf()), version_base="1.3"):
        for group, _ in chosen:
            try:
                config.validate(compose(f"solo_{group}"))
            except Exception as exc:  # noqa: BLE001 - any failure makes the group unusable here
                out[group] = user_error(exc) or f"{type(exc).__name__}: {exc}"
    return out


@functools.cache
def primary() -> tuple[Path, str]:
    """(config dir, config name) of a primary config that composes: a copy of conf/config.yaml without the
    groups that are absent or broken (``broken_groups``), finding the groups in conf/ via hydra.searchpath."""
    skip = set(absent_groups()) | set(broken_groups())
    _write_primary("reliability", lambda g: g not in skip)
    return _scratch_conf(), "reliability"


def cli_flags() -> list[str]:
    """Extra CLI arguments selecting ``primary()``: none once every group of conf/config.yaml is usable."""
    if not absent_groups() and not broken_groups():
        return []
    where, name = primary()
    return [f"--config-dir={where}", f"--config-name={name}"]


# --- in-process composition -----------------------------------------------------------------------
@contextmanager
def hydra_context() -> Iterator[None]:
    """Hydra's compose API initialised on the primary config (nothing else may hold GlobalHydra)."""
    config.register()
    GlobalHydra.instance().clear()
    where, _ = primary()
    with initialize_config_dir(config_dir=str(where), version_base="1.3"):
        yield


@functools.cache
def _base(name: str, choices: tuple[str, ...]) -> DictConfig:
    with hydra_context():
        return compose(name, overrides=list(choices))


def base(**choices: str) -> DictConfig:
    """The composed config for group options ``choices`` (e.g. trajectory="perry_ss6"); cached, do not edit.

    With one group, the config holds only that group and the top-level keys (``solo_<group>``): validation
    then runs that group's validator alone, which keeps the fuzzing fast.
    """
    solo = len(choices) == 1 and next(iter(choices)) in default_options()
    name = f"solo_{next(iter(choices))}" if solo else primary()[1]
    return _base(name, tuple(f"{g}={o}" for g, o in sorted(choices.items())))


_PARSER = OverridesParser.create()


def outcome(choices: dict[str, str], overrides: list[str], *, whole: bool = False) -> str | None:
    """What ``python -m pipeline`` would say about ``overrides`` on top of ``choices``: None if the config
    composes and validates, else its one-line error. Raises whatever the CLI would show as a traceback.
    ``whole``: compose every group even for one choice (``base`` keeps only that group), for checks across groups.

    Fast path: value overrides are applied to a copy of the composed config exactly as Hydra applies them
    (``ConfigLoaderImpl._apply_overrides_to_config``, after setting the struct flag); group choices are
    composed once per combination. ``test_fast_path_matches_compose`` checks the two agree.
    """
    try:
        picked = tuple(f"{g}={o}" for g, o in sorted(choices.items()))
        cfg = copy.deepcopy(_base(primary()[1], picked) if whole else base(**choices))
        OmegaConf.set_struct(cfg, True)
        ConfigLoaderImpl._apply_overrides_to_config(_PARSER.parse_overrides(overrides), cfg)
        config.validate(cfg)
    except Exception as exc:  # noqa: BLE001 - classified exactly like pipeline.__main__.main
        message = user_error(exc)
        if message is None:
            raise
        return message
    return None


def outcome_composed(choices: dict[str, str], overrides: list[str]) -> str | None:
    """``outcome`` through Hydra's compose API (slow: ~0.3 s per call)."""
    try:
        with hydra_context():
            cfg = compose(primary()[1], overrides=[*(f"{g}={o}" for g, o in choices.items()), *overrides])
        config.validate(cfg)
    except Exception as exc:  # noqa: BLE001
        message = user_error(exc)
        if message is None:
            raise
        return message
    return None


# --- the real CLI -----------------------------------------------------------------------------------
def command(*overrides: str, cache_dir: Path, run_dir: Path) -> list[str]:
    """``python -m pipeline`` with the cache, run and report directories of a test (as tests.helpers)."""
    return [sys.executable, "-m", "pipeline", f"cache.dir={cache_dir}", f"hydra.run.dir={run_dir}",
            f"report.dir={run_dir.parent / 'reports'}", *overrides, *cli_flags()]


def run(*overrides: str, cache_dir: Path, run_dir: Path, timeout: float = 300,
        prefix: tuple[str, ...] = ()) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*prefix, *command(*overrides, cache_dir=cache_dir, run_dir=run_dir)], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)


def run_here(*overrides: str, cache_dir: Path, run_dir: Path) -> subprocess.CompletedProcess[str]:
    """``run`` in this process (tests/helpers.py ``main_in_process``): for the cases where the process itself
    (a kill, a signal, another mount namespace, processes racing) is not what is tested."""
    return main_in_process(command(*overrides, cache_dir=cache_dir, run_dir=run_dir)[3:])


def start(*overrides: str, cache_dir: Path, run_dir: Path) -> subprocess.Popen[str]:
    return subprocess.Popen(command(*overrides, cache_dir=cache_dir, run_dir=run_dir), cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)


def ok(proc: subprocess.CompletedProcess[str]) -> subprocess.CompletedProcess[str]:
    assert proc.returncode == 0, f"pipeline failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return proc


# --- cache and run directories ----------------------------------------------------------------------
def entries(cache_dir: Path, stage: str | None = None) -> list[Path]:
    """Sealed-looking entries ``<cache>/<stage>/<key>/`` (any directory not a scratch one)."""
    if not cache_dir.exists():
        return []
    homes = [cache_dir / stage] if stage else [p for p in cache_dir.iterdir() if p.is_dir()]
    return sorted(p for h in homes if h.is_dir() for p in h.iterdir() if p.is_dir() and not p.name.startswith("."))


def scratch(cache_dir: Path) -> list[Path]:
    """Temporary ``.tmp-*`` directories anywhere in the cache."""
    return sorted(cache_dir.glob("*/.tmp-*")) if cache_dir.exists() else []


def manifest(directory: Path) -> dict[str, Any]:
    return json.loads((directory / "manifest.json").read_text())


def marked_complete(run_dir: Path) -> list[Path]:
    """Stage directories of a run directory that carry a manifest (i.e. claim to be complete)."""
    return sorted(p.parent for p in run_dir.glob("*/manifest.json")) if run_dir.exists() else []


def stage_lines(stdout: str, stage: str) -> list[str]:
    """The "<stage>: computed|cached in ..." log lines of a run."""
    return [line for line in stdout.splitlines() if f"] {stage}: computed" in line or f"] {stage}: cached" in line]


def can_chattr(path: Path) -> bool:
    """Whether ``chattr +i`` works here (root on ext4/xfs/btrfs; not on tmpfs, overlayfs or without the
    CAP_LINUX_IMMUTABLE capability)."""
    probe = path / ".chattr-probe"
    probe.write_text("")
    try:
        if shutil.which("chattr") is None:
            return False
        done = subprocess.run(["chattr", "+i", str(probe)], capture_output=True).returncode == 0
        if done:
            subprocess.run(["chattr", "-i", str(probe)], check=True)
        return done
    finally:
        probe.unlink()


def is_root() -> bool:
    return os.geteuid() == 0


def outcome_of(*overrides: str) -> str | None:
    """``outcome`` of a command line's overrides on the whole config: ``group=option`` entries (any group of the
    defaults list, ``experiment`` too) choose options, the others set values."""
    groups = {e[0] for e in map(_entry, _defaults()) if e}
    choices = {k: v for k, _, v in (o.partition("=") for o in overrides) if k in groups}
    return outcome(choices, [o for o in overrides if o.partition("=")[0] not in groups], whole=True)
