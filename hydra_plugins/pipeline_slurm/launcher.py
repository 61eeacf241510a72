"""hydra-submitit-launcher 1.2.0's SlurmLauncher, checked before submitting and kept alive by a cancelled job.

``conf/hydra/launcher/slurm.yaml`` selects it (Hydra instantiates launchers only from ``hydra_plugins.*``).
Two changes to the plugin's launcher, nothing else:

- ``setup`` (before Hydra creates the sweep directory): one error line for a cluster that cannot take the
  sweep — no ``sbatch``/``squeue``/``sinfo`` on PATH, slurmctld not answering, a partition it does not
  have, a ``timeout_min`` below 1.
- ``launch`` submits the jobs as one job array as the plugin does, but waits for them on their result files
  and ``squeue`` (the plugin waits through submitit's ``sacct`` poll, which never ends for a cancelled job
  when SLURM accounting is off, and raises for one when it is on), then writes
  ``<sweep dir>/slurm_jobs.json``: per job its number, overrides, SLURM job id, state, node and elapsed
  time as ``squeue`` last showed them. A job that ended without a result (cancelled, timed out, killed) is
  logged and listed there; the other jobs' results and the sweep report are not lost, and rerunning the
  sweep completes it from the cache.
"""
from __future__ import annotations

import getpass
import logging
import os
import shutil
import subprocess
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hydra.core.singleton import Singleton
from hydra.core.utils import JobReturn, JobStatus, filter_overrides
from hydra.types import HydraContext, TaskFunction
from hydra_plugins.hydra_submitit_launcher import submitit_launcher
from hydra_plugins.hydra_submitit_launcher.config import BaseQueueConf
from omegaconf import DictConfig, OmegaConf

from pipeline.engine.artifacts import dump_json
from pipeline.errors import ConfigError

log = logging.getLogger(__name__)
JOBS_FILE = "slurm_jobs.json"
ACTIVE = {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "SUSPENDED", "REQUEUED", "REQUEUE_HOLD",
          "REQUEUE_FED", "RESIZING", "SIGNALING", "STAGE_OUT", "STOPPED", "RESV_DEL_HOLD"}
POLL_S = 2.0         # squeue at most this often while a job has not written its result
RESULT_POLL_S = 0.25  # result files looked for this often (a stat each)
RESULT_WAIT_S = 60.0  # a COMPLETED job's result file may show up late on NFS (attribute caching)
COMMAND_TIMEOUT_S = 60


def _slurm(*args: str) -> str:
    """Output of a SLURM command; ConfigError naming the command if it is missing, fails or hangs."""
    if shutil.which(args[0]) is None:
        raise ConfigError(f"hydra/launcher=slurm: command {args[0]!r} not found on PATH; run on a SLURM login "
                          "node (or start the local test cluster: tests/cluster/slurm_local.sh up)")
    try:
        proc = subprocess.run(args, capture_output=True, text=True, timeout=COMMAND_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        raise ConfigError(f"hydra/launcher=slurm: {' '.join(args)} got no answer in {COMMAND_TIMEOUT_S} s; "
                          "is slurmctld running?") from None
    if proc.returncode != 0:
        why = " ".join(proc.stderr.split()) or f"exit status {proc.returncode}"
        raise ConfigError(f"hydra/launcher=slurm: {' '.join(args)} failed ({why}); is slurmctld running "
                          "(`scontrol ping`)?")
    return proc.stdout


def check_cluster(params: dict[str, Any]) -> None:
    """Raise ConfigError for launcher settings or a cluster that cannot take the sweep."""
    timeout = params.get("timeout_min")
    if not isinstance(timeout, int) or isinstance(timeout, bool) or timeout < 1:
        raise ConfigError(f"hydra.launcher.timeout_min: must be a whole number of minutes >= 1, got {timeout!r}; "
                          "set it to each job's wall-clock limit")
    for key in ("cpus_per_task", "nodes", "tasks_per_node"):
        value = params.get(key)
        if value is not None and (not isinstance(value, int) or value < 1):
            raise ConfigError(f"hydra.launcher.{key}: must be a whole number >= 1, got {value!r}")
    for command in ("sbatch", "squeue"):
        if shutil.which(command) is None:
            _slurm(command)  # raises, naming it
    partitions = {p.rstrip("*") for p in _slurm("sinfo", "--noheader", "--format=%P").split()}
    partition = params.get("partition")
    if partition is not None and str(partition) not in partitions:
        raise ConfigError(f"hydra.launcher.partition: no partition {partition!r} on this cluster; "
                          f"partitions: {', '.join(sorted(partitions)) or 'none'} (null = the default)")


def queue_rows(user: str) -> dict[str, dict[str, str]] | None:
    """``squeue`` rows of the user's jobs, pending to recently finished, by job id (``<array id>_<task>``
    for array jobs, as submitit names them); None if squeue did not answer."""
    try:
        proc = subprocess.run(["squeue", "--noheader", "--array", "--states=all", f"--user={user}",
                               "--format=%i|%A|%T|%N|%M"], capture_output=True, text=True, timeout=COMMAND_TIMEOUT_S)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if proc.returncode != 0:
        return None
    rows = {}
    for line in proc.stdout.splitlines():
        parts = line.strip().split("|")
        if len(parts) == 5:
            rows[parts[0]] = {"job_id": parts[1], "state": parts[2], "node": parts[3], "elapsed": parts[4]}
    return rows


def wait(jobs: Sequence[Any]) -> dict[str, dict[str, str]]:
    """Wait until no job is active in ``squeue`` (or, if squeue does not answer, each has its result file);
    return the last row seen of each job. squeue is asked every POLL_S, and at once when every pending job
    has written its result file (looked for every RESULT_POLL_S): the sweep goes on as its last job ends."""
    user = getpass.getuser()
    last: dict[str, dict[str, str]] = {}
    pending = {job.job_id: job for job in jobs}
    asked = -POLL_S
    while pending:
        results = all(job.paths.result_pickle.exists() for job in pending.values())
        if not results and time.monotonic() - asked < POLL_S:
            time.sleep(RESULT_POLL_S)
            continue
        asked = time.monotonic()
        rows = queue_rows(user)
        for job_id, job in list(pending.items()):
            row = None if rows is None else rows.get(job_id)
            if row is not None:
                last[job_id] = row
            if (rows is None and job.paths.result_pickle.exists()) or (rows is not None and (
                    row is None or row["state"].split()[0] not in ACTIVE)):
                del pending[job_id]
        if pending:
            time.sleep(RESULT_POLL_S)
    return last


def _result_file(job: Any, state: str) -> Path | None:
    path = job.paths.result_pickle
    deadline = time.monotonic() + (RESULT_WAIT_S if state == "COMPLETED" else 0)
    while not path.exists() and time.monotonic() < deadline:
        time.sleep(1)
    return path if path.exists() else None


class SlurmLauncher(submitit_launcher.SlurmLauncher):
    """The plugin's SlurmLauncher with ``check_cluster`` before anything is submitted and jobs that may end
    without a result (see the module docstring)."""

    def setup(self, *, hydra_context: HydraContext, task_function: TaskFunction, config: DictConfig) -> None:
        check_cluster(self.params)
        super().setup(hydra_context=hydra_context, task_function=task_function, config=config)

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int) -> Sequence[JobReturn]:
        """The plugin's ``launch`` (executor from the launcher parameters, one job array) up to the wait."""
        import submitit

        assert self.config is not None
        specific = {"max_num_timeout"}
        executor = submitit.AutoExecutor(
            cluster=self._EXECUTOR, folder=self.params["submitit_folder"],
            **{f"{self._EXECUTOR}_{k}": v for k, v in self.params.items() if k in specific})
        base = set(OmegaConf.structured(BaseQueueConf).keys())
        executor.update_parameters(**{k if k in base else f"{self._EXECUTOR}_{k}": v
                                      for k, v in self.params.items() if k not in specific | {"submitit_folder"}})
        sweep_dir = Path(str(self.config.hydra.sweep.dir))
        sweep_dir.mkdir(parents=True, exist_ok=True)
        if "mode" in self.config.hydra.sweep:
            os.chmod(sweep_dir, mode=int(str(self.config.hydra.sweep.mode), 8))
        log.info(f"Submitit '{self._EXECUTOR}' sweep output dir : {sweep_dir}")
        nums = [initial_job_idx + i for i in range(len(job_overrides))]
        for num, overrides in zip(nums, job_overrides, strict=True):
            log.info(f"\t#{num} : {' '.join(filter_overrides(overrides))}")
        state = Singleton.get_state()
        jobs = executor.map_array(self, [list(o) for o in job_overrides], ["hydra.sweep.dir"] * len(nums), nums,
                                  [f"job_id_for_{n}" for n in nums], [state] * len(nums))
        rows = wait(jobs)
        returns, records = [], []
        for num, overrides, job in zip(nums, job_overrides, jobs, strict=True):
            row = rows.get(job.job_id, {"job_id": job.job_id, "state": "UNKNOWN", "node": "", "elapsed": ""})
            records.append({"num": num, "overrides": list(overrides), "array_id": job.job_id, **row})
            if _result_file(job, row["state"]) is not None:
                returns.append(job.results()[0])
                continue
            log.error("job %d (SLURM %s) ended %s without a result; see %s; rerun the sweep to complete it",
                      num, row["job_id"], row["state"], job.paths.stderr)
            # COMPLETED for Hydra's sweeper (it raises on any other status and would abort the sweep):
            # the sweep report lists the job with its SLURM state, as it lists a job that wrote error.txt.
            returns.append(JobReturn(overrides=list(overrides), status=JobStatus.COMPLETED))
        dump_json(records, sweep_dir / JOBS_FILE)
        return returns
