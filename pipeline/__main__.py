"""The Hydra app: compose → validate → run stages → record. ``python -m pipeline [overrides]``."""
from __future__ import annotations

import logging
import os
import re
import signal
import sys
import time
from pathlib import Path
from typing import Any, cast

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.types import Override
from hydra.errors import HydraException
from hydra.types import RunMode
from omegaconf import DictConfig
from omegaconf.errors import OmegaConfBaseException

from pipeline.engine import config, interrupt
from pipeline.engine.artifacts import ROOT, code_version, package_versions
from pipeline.engine.runner import run_stages
from pipeline.errors import PipelineError

log = logging.getLogger("pipeline")


_FAILED: list[str] = []
"""The one-line message of a failed single run, printed by ``main`` (raising it out of the task function
would make Hydra print a second line, "Error executing job with overrides: ...")."""


@hydra.main(config_path=str(ROOT / "conf"), config_name="config", version_base="1.3")
def app(cfg: DictConfig) -> None:
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    multirun = HydraConfig.get().mode == RunMode.MULTIRUN
    try:
        config.validate(cfg)
        record: dict[str, Any]
        record = {"code": code_version(), "packages": package_versions(), "python": sys.version.split()[0],
                  "started": time.strftime("%Y-%m-%dT%H:%M:%S"), "run_dir": str(run_dir),
                  "overrides": list(HydraConfig.get().overrides.task)}
        if "SLURM_JOB_ID" in os.environ:  # a SLURM job: which one, and where (the sweep report lists both)
            record |= {"slurm_job_id": os.environ["SLURM_JOB_ID"], "slurm_node": os.environ.get("SLURMD_NODENAME")}
        run_stages(cfg, run_dir, record)
    except (PipelineError, OmegaConfBaseException, OSError) as exc:
        message = user_error(exc) or str(exc)
        if not multirun:
            _FAILED.append(message)
            return
        # A failed job must not lose the others: record it for the sweep report, then go on.
        (run_dir / "error.txt").write_text(f"{message}\n")
        log.error("job failed: %s", message)
        return
    except Exception as exc:
        if _interrupted(exc):  # Ctrl-C inside a C extension (CasADi's SWIG layer) arrives as another error
            raise KeyboardInterrupt from exc
        raise
    log.info("run directory: %s", run_dir)
    report = run_dir / "report" / "index.html"
    if report.exists():
        log.info("report: %s", report.resolve())


def user_error(exc: BaseException) -> str | None:
    """The one-line report of an error the user can fix (config, data, numerics, file system); None for a bug."""
    if isinstance(exc, PipelineError):
        text = str(exc)
    elif isinstance(exc, (HydraException, OmegaConfBaseException)):  # before OSError: MissingConfigException is one
        text = one_line(exc)
    elif isinstance(exc, OSError) or isinstance(exc.__cause__, OSError) and "configure handler" in str(exc):
        # (logging.config's "Unable to configure handler 'file'": Hydra could not open the run log)
        err = exc if isinstance(exc, OSError) else cast(OSError, exc.__cause__)
        text = f"{err.filename or 'output'}: cannot write ({err.strerror or err}); check free space and permissions"
    elif isinstance(exc, AssertionError) and (override := _failed_override(exc)) is not None:
        text = (f"{override.key_or_group}: cannot be set, a node above it is null; set that whole node instead "
                f"(override {override.input_line!r})")
    else:
        return None
    return re.sub(r"\s*\n\s*", " ", text.strip())


def _chain(exc: BaseException | None) -> list[BaseException]:
    """``exc`` and the exceptions it was raised from or during, outermost first."""
    chain: list[BaseException] = []
    while exc is not None and exc not in chain:
        chain.append(exc)
        exc = exc.__cause__ or exc.__context__
    return chain


def _interrupted(exc: BaseException) -> bool:
    """Whether ``exc`` came from a Ctrl-C: one arrived, or a KeyboardInterrupt is in its cause chain."""
    return bool(interrupt.SIGNALS) or any(isinstance(err, KeyboardInterrupt) for err in _chain(exc))


def one_line(exc: BaseException) -> str:
    """A Hydra/OmegaConf error as one line naming the key (the cause chain is searched for one)."""
    chain = _chain(exc)
    for err in chain:
        key = getattr(err, "full_key", None)
        if isinstance(err, OmegaConfBaseException) and key:
            msg = str(err).split("\n")[0]
            return f"{key}: {msg}"
    text = str(chain[0]).split("Config search path")[0]
    text = re.sub(r"\s+", " ", text).strip()
    return text.replace("Available options in", "; available options in")


def _failed_override(exc: BaseException) -> Override | None:
    """The command-line override Hydra was applying when ``exc`` was raised, if any.

    OmegaConf asserts (instead of raising a config error) when an override sets a key below a null node,
    e.g. ``trajectory.ship.target_range.roll_deg=5`` while ``target_range`` is null.
    """
    tb = exc.__traceback__
    while tb is not None:
        if tb.tb_frame.f_code.co_name == "_apply_overrides_to_config":
            override = tb.tb_frame.f_locals.get("override")
            return override if isinstance(override, Override) else None
        tb = tb.tb_next
    return None


def main() -> None:
    os.environ["HYDRA_FULL_ERROR"] = "1"  # let errors reach us, so each is reported as one line
    logging.captureWarnings(True)  # numpy's RuntimeWarnings go to the run log, not to stderr beside the error
    config.register()
    signal.signal(signal.SIGINT, interrupt.on_sigint)
    sys.unraisablehook = interrupt.unraisable
    try:
        app()
        interrupt.check()  # a Ctrl-C swallowed after the last stage's check (e.g. in the report)
    except (KeyboardInterrupt, Exception) as exc:  # noqa: BLE001 - user errors become one line, bugs re-raised
        if isinstance(exc, KeyboardInterrupt) or _interrupted(exc):
            print("error: interrupted; completed stages stay cached, rerun to continue", file=sys.stderr)
            sys.exit(130)
        message = user_error(exc)  # e.g. OSError: Hydra could not create the run directory (read-only, full)
        if message is None:
            raise
        _FAILED.append(message)
    if _FAILED:
        print(f"error: {_FAILED[0]}", file=sys.stderr)
        sys.exit(2)


def exit_interrupted() -> None:
    """Leave with status 130 (128 + SIGINT) whatever the interpreter's shutdown would do: after a Ctrl-C that a C
    extension took mid-call, CPython at times ends the process by SIGINT (status -2) although ``sys.exit(130)`` was
    raised (seen once in ~10 interrupted runs). Logs and streams are flushed first; every stage's ``finally`` (its
    temporary cache entry removed) has already run."""
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(130)


if __name__ == "__main__":
    try:
        main()
    except SystemExit as exc:
        if exc.code == 130:   # an in-process caller of main() (the tests) gets the SystemExit itself
            exit_interrupted()
        raise
