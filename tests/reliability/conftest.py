"""Hypothesis profiles for the reliability suite and a closing count of fuzzed configs and fault cases.

``HYPOTHESIS_PROFILE=long`` multiplies every example budget of this suite by 20 (and removes deadlines in
the whole session): ``HYPOTHESIS_PROFILE=long .venv/bin/python -m pytest tests/reliability -q`` (~15 min).
"""
from __future__ import annotations

import os

from hypothesis import settings

from tests.reliability.harness import STATS

settings.register_profile("long", max_examples=2000, deadline=None)
if os.environ.get("HYPOTHESIS_PROFILE") == "long":
    settings.load_profile("long")


def pytest_terminal_summary(terminalreporter) -> None:  # type: ignore[no-untyped-def]
    ours = [r for r in terminalreporter.stats.get("passed", []) if "tests/reliability/" in r.nodeid]
    if not ours and not STATS:
        return
    faults = [r for r in ours if "test_config_fuzz.py" not in r.nodeid]
    terminalreporter.write_line(
        f"reliability: {STATS['fuzzed']} invalid configs fuzzed in-process, {STATS['fuzzed_cli']} through the CLI, "
        f"{STATS['valid']} valid ones accepted, {STATS['sweep']} per-key sweep cases; {len(faults)} fault-case "
        f"tests passed (within them {STATS['tamper_cases']} tampered files, {STATS['data_cases']} damaged inputs)")
