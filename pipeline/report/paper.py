"""Paper values (``data/paper/<stage>.csv``) joined with a stage's metrics: the comparison table.

A row ``item,source,paper,unit,metric,tolerance,note[,match][,target][,basis][,tolerance_reason][,in_range][,headline]``
compares
the seed's value ``paper`` with the metric at the dotted path ``metric`` of the stage's metrics.json. Status:

- ``outside the characterised range`` — ``in_range`` names a boolean metric (e.g. the SEA spring's deflection
  within the 0–30° it was characterised over) and it is false: ours extrapolates a model beyond its data;
- ``by construction`` / ``chosen to match`` / ``fitted`` — the row's ``basis``: "ours" was set from the paper (an
  input rescaled to the paper's value, a number computed from the paper's own), picked among readings (or an
  input back-solved) as the one closest to it, or the output of parameters identified on it; such a row never
  reads "matches", whatever the difference.
  ``independent``: ours is computed without the paper's value (the shipped tables state one of the three on
  every row; tests/report/test_paper_data.py);
- ``matches``       — a tolerance is given and |ours − paper| ≤ tolerance (``tolerance_reason`` says why that
  tolerance, shown with the status);
- ``differs``       — otherwise (the row's note, the documented reason, is shown with it);
- ``beats target`` / ``misses target`` — no tolerance, and the ``target`` column states a rule
  ``[ours] <op> [k ×|*] [paper]`` with op one of < <= ≤ > >= ≥, e.g. ``<= paper`` (at most the paper's
  value), ``< 0.5*paper``, ``>= 90``;
- ``not computed``  — the metric is absent from metrics.json (or is not a number);
- ``out of reach``  — set by :func:`out_of_reach` on a tenfold-target row that misses when the bound stage
  computed that no controller at the run's rate meets the tenfold target in all six DOFs at once.

``match`` (optional) is ``key=value[;key=value]``: the row applies only when every top-level metrics
entry ``key`` equals ``value`` (compared as numbers when both are numbers, else as case-insensitive text).
"""
from __future__ import annotations

import csv
import math
import operator
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pipeline.errors import DataError
from pipeline.report.values import fmt, is_number, lookup

COLUMNS = ("item", "source", "paper", "unit", "metric", "tolerance", "note")
OPS: dict[str, Callable[[float, float], bool]] = {"<": operator.lt, "<=": operator.le, "≤": operator.le,
                                                   ">": operator.gt, ">=": operator.ge, "≥": operator.ge}
_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_TARGET = re.compile(rf"^\s*(?:target\s*:\s*)?(?:ours\s*)?(?P<op><=|>=|≤|≥|<|>)\s*(?P<k>{_NUM})?\s*[*×x]?\s*"
                     r"(?P<paper>paper)?\s*$", re.IGNORECASE)
BASES = ("by construction", "chosen to match", "fitted")
"""Values of the ``basis`` column for which "ours" was set from the paper (``fitted``: parameters identified on this
very number): the row gets that status, never "matches"."""
INDEPENDENT = "independent"
"""The ``basis`` of a row whose "ours" is computed without the paper's value (the status follows the difference)."""
TENFOLD = 6.0 / 100.0
"""S = Σ_j (RMSE_j / Table 4.2_j)² of a controller beating Table 4.2 tenfold in every DOF: at most 6 × 0.1²."""


@dataclass(frozen=True)
class PaperRow:
    """One number the seed reports, where it is, and what we compare it with."""

    item: str
    source: str
    paper: float
    unit: str
    metric: str
    tolerance: float | None
    note: str
    match: dict[str, str] = field(default_factory=dict)
    target: str = ""      # the beat-by rule (``<= 0.1*paper``), empty if none
    basis: str = ""       # empty, INDEPENDENT or one of BASES
    tolerance_reason: str = ""   # why this tolerance (shown with "matches")
    in_range: str = ""    # dotted path of a boolean metric: false -> "outside the characterised range"
    headline: bool = False   # the stage's headline result: the report opens with it


@dataclass(frozen=True)
class Target:
    """A "beat by" rule from a note: ours <op> k·paper (``of_paper``) or ours <op> k."""

    op: str
    k: float
    of_paper: bool

    def threshold(self, paper: float) -> float:
        return self.k * paper if self.of_paper else self.k

    def text(self) -> str:
        rhs = ("paper" if self.k == 1 else f"{fmt(self.k)} × paper") if self.of_paper else fmt(self.k)
        return f"ours {self.op} {rhs}"


@dataclass(frozen=True)
class Comparison:
    """A paper row beside our value."""

    row: PaperRow
    ours: float | None
    difference: float | None
    status: str   # by construction | chosen to match | matches | differs | beats target | misses target |
    #               not computed | out of reach | outside the characterised range
    detail: str   # the tolerance, the rule, or the documented reason


def paper_file(stage: str, paper_dir: Path) -> Path:
    return paper_dir / f"{stage}.csv"


def _number(text: str, path: Path, line: int, column: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise DataError(f"{path}: line {line}, column {column}: not a number: {text!r}") from None


def _match(text: str, path: Path, line: int) -> dict[str, str]:
    pairs = {}
    for part in filter(None, (p.strip() for p in text.split(";"))):
        key, sep, value = part.partition("=")
        if not sep or not key.strip():
            raise DataError(f"{path}: line {line}, column match: expected key=value[;key=value], got {text!r}")
        pairs[key.strip()] = value.strip()
    return pairs


def load_paper(path: Path) -> list[PaperRow]:
    """The rows of a paper-values CSV (DataError naming the file and line if malformed)."""
    try:
        with path.open(newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
            if missing:
                raise DataError(f"{path}: missing column(s) {', '.join(missing)}; expected {','.join(COLUMNS)}[,match]")
            rows = []
            for line, rec in enumerate(reader, start=2):
                get = {k: (v or "").strip() for k, v in rec.items() if k is not None}
                if not get["metric"]:
                    raise DataError(f"{path}: line {line}, column metric: empty")
                tol = get["tolerance"]
                tolerance = _number(tol, path, line, "tolerance") if tol else None
                if tolerance is not None and not tolerance >= 0:
                    raise DataError(f"{path}: line {line}, column tolerance: must be >= 0, got {tol}")
                target, basis = get.get("target", ""), get.get("basis", "")
                if target and parse_target(target) is None:
                    raise DataError(f"{path}: line {line}, column target: expected [ours] <op> [k*][paper], e.g. "
                                    f"<= 0.1*paper; got {target!r}")
                if basis and basis not in (*BASES, INDEPENDENT):
                    raise DataError(f"{path}: line {line}, column basis: one of {', '.join(BASES)}, {INDEPENDENT} "
                                    f"or empty; got {basis!r}")
                rows.append(PaperRow(get["item"], get["source"], _number(get["paper"], path, line, "paper"),
                                     get["unit"], get["metric"], tolerance, get["note"],
                                     _match(get.get("match", ""), path, line), target, basis,
                                     get.get("tolerance_reason", ""), get.get("in_range", ""),
                                     bool(get.get("headline", ""))))
    except FileNotFoundError:
        raise DataError(f"{path}: missing") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise DataError(f"{path}: not a readable CSV ({exc})") from None
    return rows


def _equal(value: Any, wanted: str) -> bool:
    if is_number(value):
        try:
            return float(value) == float(wanted)
        except ValueError:
            return False
    return str(value).strip().lower() == wanted.lower()


def applies(row: PaperRow, metrics: dict[str, Any]) -> bool:
    """Whether the row's ``match`` condition holds for these metrics (no condition: always)."""
    return all(key in metrics and _equal(metrics[key], value) for key, value in row.match.items())


def parse_target(text: str) -> Target | None:
    """The target rule of a ``target`` cell (see the module docstring), or None if it is not one."""
    m = _TARGET.search(text)
    if m is None or (m["k"] is None and m["paper"] is None):
        return None
    return Target(op=m["op"], k=float(m["k"]) if m["k"] is not None else 1.0, of_paper=m["paper"] is not None)


def compare(row: PaperRow, metrics: dict[str, Any]) -> Comparison:
    """Join one paper row with our metrics (see the module docstring for the status rules)."""
    value = lookup(metrics, row.metric)
    if value is None:
        return Comparison(row, None, None, "not computed", f"no metric {row.metric} in metrics.json")
    if not is_number(value):
        return Comparison(row, None, None, "not computed", f"{row.metric} is not a number: {str(value)[:60]}")
    ours = float(value)
    diff = ours - row.paper
    if row.in_range and lookup(metrics, row.in_range) is False:
        return Comparison(row, ours, diff, "outside the characterised range",
                          f"{row.in_range} is false; {row.note}" if row.note else f"{row.in_range} is false")
    if row.basis in BASES:
        return Comparison(row, ours, diff, row.basis, row.note or "ours is set from the paper's value")
    if row.tolerance is not None:
        ok = abs(diff) <= row.tolerance
        why = f" ({row.tolerance_reason})" if row.tolerance_reason else ""
        return Comparison(row, ours, diff, "matches" if ok else "differs",
                          f"|Δ| ≤ {fmt(row.tolerance)}{why}" if ok else row.note or f"|Δ| > {fmt(row.tolerance)}")
    target = parse_target(row.target) if row.target else None
    if target is not None:
        ok = OPS[target.op](ours, target.threshold(row.paper))
        return Comparison(row, ours, diff, "beats target" if ok else "misses target", target.text())
    return Comparison(row, ours, diff, "differs", row.note or "no tolerance given")


def comparisons(rows: list[PaperRow], metrics: dict[str, Any]) -> tuple[list[Comparison], int]:
    """The comparisons of the rows that apply to ``metrics``, and how many rows did not apply."""
    used = [r for r in rows if applies(r, metrics)]
    return [compare(r, metrics) for r in used], len(rows) - len(used)


def out_of_reach(comps: list[Comparison], bound: dict[str, Any] | None) -> list[Comparison]:
    """``comps`` with every missed tenfold-target row (target ``<= 0.1*paper`` on a Table 4.2 RMSE/NRMSE, or
    a threshold of TENFOLD on a sum S of six squared ratios) re-labelled "out of reach" when the bound stage's S*
    (its metrics ``sum_sq``, converged; the bound of the same run's control stage) exceeds TENFOLD: then no controller
    at this rate meets the tenfold target in all six DOFs at once. The detail gives S* and what is in reach,
    F* = √(6/S*) (beating Table 4.2 by F* in every DOF at once). Other rows, and every row without such a bound,
    unchanged."""
    if not bound or not bound.get("converged") or not is_number(bound.get("sum_sq")) or bound["sum_sq"] <= TENFOLD:
        return comps
    s = float(bound["sum_sq"])
    detail = (f"bound: S* = {fmt(s)} > {fmt(TENFOLD)} ({bound.get('optimum', 'local optimum')}): no controller at "
              f"this rate beats Table 4.2 tenfold in all six DOFs at once; in reach: F* = {fmt((6.0 / s) ** 0.5)}× "
              "in every DOF at once")
    out = []
    for c in comps:
        t = parse_target(c.row.target) if c.row.target else None
        tenfold = (t is not None and t.of_paper and t.op in ("<", "<=", "≤")
                   and (t.k == 0.1 or math.isclose(t.threshold(c.row.paper), TENFOLD)))
        out.append(Comparison(c.row, c.ours, c.difference, "out of reach", detail)
                   if tenfold and c.status == "misses target" else c)
    return out


def paper_value(rows: list[PaperRow], metric: str, **where: Any) -> float:
    """The paper value of the one row comparing ``metric`` whose ``match`` holds for ``where`` (e.g. update_hz=1):
    how a stage that needs a seed number reads it from data/paper/ instead of keeping a copy."""
    found = [r.paper for r in rows if r.metric == metric and applies(r, where)]
    if len(found) != 1:
        raise DataError(f"data/paper: {len(found)} rows for {metric} with {where}; expected exactly one")
    return found[0]


PAPER_DIR = Path(__file__).resolve().parents[2] / "data" / "paper"
"""Where the paper values live (data/paper/<stage>.csv)."""


def paper_rows(stage: str, paper_dir: Path = PAPER_DIR) -> list[PaperRow]:
    """The rows of data/paper/<stage>.csv."""
    return load_paper(paper_file(stage, paper_dir))


def seed_table(stage: str, name: str, paper_dir: Path = PAPER_DIR) -> list[dict[str, float]]:
    """A seed table a stage consumes, ``data/paper/<stage>_<name>.csv``, as rows of numbers (part of the stage's
    cache key, like its paper values)."""
    path = paper_dir / f"{stage}_{name}.csv"
    try:
        with path.open(newline="") as f:
            return [{k: _number(v, path, line, k) for k, v in rec.items()}
                    for line, rec in enumerate(csv.DictReader(f), start=2)]
    except FileNotFoundError:
        raise DataError(f"{path}: missing") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise DataError(f"{path}: not a readable CSV ({exc})") from None
