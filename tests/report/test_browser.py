"""Generated reports in a real browser (headless Chromium): every image loads, no link is broken."""
import pytest

from pipeline.report.run_report import build_run_report
from pipeline.report.sweep import build_sweep_report
from tests.report.browser import check_page, chromium
from tests.report.fakes import DESIGNS, make_run, paper_csv, workspace_metrics, workspace_paper

pytestmark = pytest.mark.browser


def test_run_report_in_chromium(tmp_path):
    chromium()
    run = make_run(tmp_path / "run", {"demo": {"x": 1.0}, "other": {"y": 2}})
    paper_csv(tmp_path / "paper", "demo", ["x,Table 1,1.0,m,x,0.1,"])
    for embed, out in ((False, tmp_path / "beside"), (True, tmp_path / "embedded")):
        build_run_report(run, [out], paper_dir=tmp_path / "paper", embed=embed)
        assert check_page(out / "index.html", out / "screenshot.png", tmp_path / "profile") == []


def test_sweep_report_in_chromium(tmp_path):
    chromium()
    root = tmp_path / "sweep"
    for num, design in enumerate(DESIGNS[:3]):
        make_run(root / str(num), {"workspace": workspace_metrics(design)}, overrides=[f"rig={design}"],
                 job_num=num)
    make_run(root / "3", {}, overrides=["rig=bad"], job_num=3, error="rig: bad option")
    workspace_paper(tmp_path / "paper")
    out = root / "report"
    build_sweep_report(root, [out], paper_dir=tmp_path / "paper")
    assert check_page(out / "index.html", out / "screenshot.png", tmp_path / "profile") == []


def test_the_check_catches_a_missing_image_and_a_dead_link(tmp_path):
    chromium()
    page = tmp_path / "index.html"
    page.write_text('<html><body><img src="gone.png"><a href="#nowhere">a</a><a href="nothing.md">b</a>'
                    '<a href="https://example.org">c</a></body></html>')
    bad = check_page(page, tmp_path / "shot.png", tmp_path / "profile")
    assert len(bad) == 4 and "image gone.png did not load" in bad[0]
    assert "no such anchor" in bad[1] and "does not exist" in bad[2] and "not a local file" in bad[3]
