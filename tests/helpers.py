"""Run the CLI with the cache and run directory inside a test's tmp_path: in a subprocess (the real
``python -m pipeline``) or in the test's own process (``run_in_process``: the same ``main()``, without the
interpreter start-up, ~3 s of imports per launch)."""
from __future__ import annotations

import contextlib
import io
import json
import logging
import os
import signal
import subprocess
import sys
import traceback
from pathlib import Path
from typing import Any
from unittest import mock

ROOT = Path(__file__).resolve().parent.parent


def _arguments(overrides: tuple[str, ...], cache_dir: Path, run_dir: Path | None, multirun: bool,
               flags: tuple[str, ...] = ()) -> list[str]:
    run_dir = run_dir or cache_dir.parent / "run"
    return [*(["-m"] if multirun else []), *flags, f"cache.dir={cache_dir}", f"hydra.run.dir={run_dir}",
            f"hydra.sweep.dir={run_dir}", f"report.dir={cache_dir.parent / 'reports'}", *overrides]


def _checked(proc: subprocess.CompletedProcess[str], check: bool) -> subprocess.CompletedProcess[str]:
    if check and proc.returncode != 0:
        raise AssertionError(f"pipeline failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc


def run_pipeline(*overrides: str, cache_dir: Path, run_dir: Path | None = None, multirun: bool = False,
                 timeout: float = 600, check: bool = False) -> subprocess.CompletedProcess[str]:
    """``python -m pipeline [overrides]`` with ``cache.dir`` = cache_dir and the run dir beside it."""
    args = [sys.executable, "-m", "pipeline", *_arguments(overrides, cache_dir, run_dir, multirun)]
    return _checked(subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=timeout), check)


def run_in_process(*overrides: str, cache_dir: Path, run_dir: Path | None = None, multirun: bool = False,
                   check: bool = False, flags: tuple[str, ...] = ()) -> subprocess.CompletedProcess[str]:
    """``run_pipeline`` in this process (``main_in_process``); ``flags`` (e.g. ``--config-dir``, ``DIR``) go before
    the overrides."""
    return _checked(main_in_process(_arguments(overrides, cache_dir, run_dir, multirun, flags)), check)


def main_in_process(args: list[str]) -> subprocess.CompletedProcess[str]:
    """``python -m pipeline *args`` in this process: ``pipeline.__main__.main()`` with ``sys.argv`` set, in the
    project root (``run_pipeline``'s ``cwd``); its exit status (SystemExit's code; 1 and the traceback on stderr for
    an uncaught exception, as the interpreter does), stdout and stderr (Hydra's log handler writes to the
    redirected stdout).

    What it leaves out is the interpreter: its start-up (warnings printed while importing) and the exit status
    the operating system sees. The CLI smoke tests (``run_pipeline``) keep one case of each error kind.
    The process state ``main()`` changes (SIGINT handler, HYDRA_FULL_ERROR, captured warnings, the root
    logger's handlers, the module's failure lists) is restored afterwards.
    """
    from pipeline import __main__ as cli
    from pipeline.engine import interrupt

    root = logging.getLogger()
    saved = (sys.argv, signal.getsignal(signal.SIGINT), os.environ.get("HYDRA_FULL_ERROR"), root.handlers[:],
             root.level)
    out, err = io.StringIO(), io.StringIO()
    status = 0
    cli._FAILED.clear()
    interrupt.SIGNALS.clear()
    sys.argv = ["pipeline", *args]
    try:
        with contextlib.chdir(ROOT), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), \
                _mode_from_the_flags(args):
            try:
                cli.main()
            except SystemExit as exc:
                status = exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 1
                if isinstance(exc.code, str):
                    print(exc.code, file=sys.stderr)
            except BaseException:  # noqa: BLE001 - what the interpreter would print for an uncaught exception
                traceback.print_exc()
                status = 1
    finally:
        sys.argv, sigint, full_error, handlers, level = saved
        signal.signal(signal.SIGINT, sigint)
        if full_error is None:
            os.environ.pop("HYDRA_FULL_ERROR", None)
        else:
            os.environ["HYDRA_FULL_ERROR"] = full_error
        logging.captureWarnings(False)
        for handler in root.handlers:
            if handler not in handlers:
                handler.close()
        root.handlers[:] = handlers
        root.setLevel(level)
        cli._FAILED.clear()
        interrupt.SIGNALS.clear()
    return subprocess.CompletedProcess(["python", "-m", "pipeline", *args], status, out.getvalue(), err.getvalue())


def _mode_from_the_flags(args: list[str]) -> contextlib.AbstractContextManager[Any]:
    """Hydra composes the whole config twice per launch: once only to read ``hydra.mode`` (``Hydra.get_mode``,
    which returns None on any error), then for the run. Where nothing can set ``hydra.mode`` — conf/config.yaml does
    not, no argument mentions a ``mode``, no flag but ``-m`` picks another primary config — that first compose
    gives None, so it is skipped here (``-m`` alone then decides, as in Hydra's ``_run_app``): half the CPU of an
    in-process launch. The subprocess tests (``run_pipeline``) keep Hydra's own path."""
    from hydra._internal.hydra import Hydra
    from omegaconf import OmegaConf

    own = OmegaConf.load(ROOT / "conf" / "config.yaml").get("hydra", {}).get("mode") is None
    if own and not any("mode" in a or (a.startswith("-") and a not in ("-m", "--multirun")) for a in args):
        return mock.patch.object(Hydra, "get_mode", return_value=None)
    return contextlib.nullcontext()


def run_once(tmp_path_factory: Any, stage: str, *overrides: str) -> Path:
    """Run the pipeline once (in this process) in a fresh temporary directory (cache and run dir inside); the
    run's ``stage`` output."""
    base = tmp_path_factory.mktemp(stage)
    run_in_process(*overrides, cache_dir=base / "cache", run_dir=base / "run", check=True)
    return base / "run" / stage


def one_error_line(proc: subprocess.CompletedProcess[str]) -> str:
    """The single stderr line ``error: ...`` of a failed run (exit status 2, no traceback), without its prefix."""
    assert proc.returncode == 2, f"exit status {proc.returncode}:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}"
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    return lines[0].removeprefix("error: ")


def cli_error(*overrides: str, cache_dir: Path) -> str:
    """The one error line ``python -m pipeline [overrides]`` prints (without ``error: ``), found in this process:
    by the compose-and-validate fast path of tests/reliability/harness.py when the config is refused there
    (group options chosen on the whole config; a Hydra error names the harness's copy of config.yaml), else by
    ``run_in_process`` (the error comes from running the stages)."""
    from tests.reliability import harness

    message = harness.outcome_of(*overrides)
    if message is not None:
        return message
    return one_error_line(run_in_process(*overrides, cache_dir=cache_dir))


def metrics(run_dir: Path, stage: str) -> dict[str, Any]:
    return json.loads((run_dir / stage / "metrics.json").read_text())


def read_mcap(path: Path) -> list[tuple[str, str, dict[str, Any]]]:
    """Every message of an MCAP file as (topic, schema name, decoded JSON), via mcap's reader."""
    from mcap.reader import make_reader

    with path.open("rb") as f:
        reader = make_reader(f)
        return [(channel.topic, schema.name if schema else "", json.loads(message.data))
                for schema, channel, message in reader.iter_messages()]
