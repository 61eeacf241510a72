"""The Hydra app: compose → validate → run stages → record. ``python -m pipeline [overrides]``."""
from __future__ import annotations

import logging
import os
import re
import sys
import time
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import HydraException
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from pipeline import config
from pipeline.artifacts import ROOT, code_version, package_versions
from pipeline.errors import PipelineError
from pipeline.runner import run_stages

log = logging.getLogger("pipeline")


@hydra.main(config_path=str(ROOT / "conf"), config_name="config", version_base="1.3")
def app(cfg: DictConfig) -> None:
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    multirun = HydraConfig.get().mode == RunMode.MULTIRUN
    try:
        config.validate(cfg)
        record = {"code": code_version(), "packages": package_versions(), "python": sys.version.split()[0],
                  "started": time.strftime("%Y-%m-%dT%H:%M:%S"), "run_dir": str(run_dir),
                  "overrides": list(HydraConfig.get().overrides.task)}
        run_stages(cfg, run_dir, record)
    except PipelineError as exc:
        if not multirun:
            raise
        # A failed job must not lose the others: record it for the sweep report, then go on.
        (run_dir / "error.txt").write_text(f"{exc}\n")
        log.error("job failed: %s", exc)
        return
    log.info("run directory: %s", run_dir)
    report = run_dir / "report" / "index.html"
    if report.exists():
        log.info("report: %s", report.resolve())


def one_line(exc: BaseException) -> str:
    """A Hydra/OmegaConf error as one line naming the key (the cause chain is searched for one)."""
    chain: list[BaseException] = []
    while exc is not None and exc not in chain:
        chain.append(exc)
        exc = exc.__cause__ or exc.__context__  # type: ignore[assignment]
    for err in chain:
        key = getattr(err, "full_key", None)
        if isinstance(err, OmegaConfBaseException) and key:
            msg = str(err).split("\n")[0]
            return f"{key}: {msg}"
    text = str(chain[0]).split("Config search path")[0]
    text = re.sub(r"\s+", " ", text).strip()
    return text.replace("Available options in", "; available options in")


def main() -> None:
    os.environ["HYDRA_FULL_ERROR"] = "1"  # let errors reach us, so each is reported as one line
    config.register()
    try:
        app()
    except PipelineError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    except (HydraException, OmegaConfBaseException) as exc:
        print(f"error: {one_line(exc)}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:
        print("error: interrupted; completed stages stay cached, rerun to continue", file=sys.stderr)
        sys.exit(130)


if __name__ == "__main__":
    main()
