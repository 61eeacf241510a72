"""``python -m pipeline.report <dir>``: rebuilds a run's or a sweep's report from its directory."""
import subprocess
import sys

from tests.helpers import ROOT
from tests.report.fakes import DESIGNS, make_run, workspace_metrics, workspace_paper


def cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline.report", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def test_run_and_sweep_directories(tmp_path):
    run = make_run(tmp_path / "runs" / "r1", {"demo": {"x": 1}})
    proc = cli(run, "--reports", tmp_path / "reports")
    assert proc.returncode == 0, proc.stderr
    assert (run / "report" / "index.html").is_file() and (tmp_path / "reports" / "r1" / "report.md").is_file()
    assert f"report: {run / 'report' / 'index.html'}" in proc.stderr

    sweep = tmp_path / "multi" / "s1"
    for num, design in enumerate(DESIGNS[:2]):
        make_run(sweep / str(num), {"workspace": workspace_metrics(design)}, overrides=[f"rig={design}"],
                 job_num=num)
    workspace_paper(tmp_path / "paper")
    proc = cli(sweep, "--reports", tmp_path / "reports", "--paper-dir", tmp_path / "paper", "--embed")
    assert proc.returncode == 0, proc.stderr
    md = (tmp_path / "reports" / "s1" / "report.md").read_text()
    assert "Table 3.2 regenerated" in md and "# Sweep report — s1" in md
    assert "data:image/png;base64," in (sweep / "report" / "index.html").read_text()


def test_not_a_report_directory(tmp_path):
    proc = cli(tmp_path / "missing")
    assert proc.returncode == 2 and proc.stderr.startswith(f"error: {tmp_path / 'missing'}: not a directory")
    (tmp_path / "empty").mkdir()
    proc = cli(tmp_path / "empty")
    assert proc.returncode == 2 and "neither a run directory" in proc.stderr
