"""Where reports go and how they are written: report.md + index.html with the figures beside them."""
from __future__ import annotations

import shutil
from pathlib import Path

from pipeline.errors import PipelineError
from pipeline.report import to_html, to_markdown
from pipeline.report.doc import Document

ROOT = Path(__file__).resolve().parents[2]
"""The project root (``report.dir`` and ``data/paper`` are relative to it)."""


def reports_root(setting: str) -> Path:
    """``report.dir``: relative to the project root unless absolute."""
    path = Path(setting)
    return path if path.is_absolute() else ROOT / path


def write_document(doc: Document, out_dir: Path, embed: bool = False) -> Path:
    """Write ``out_dir/report.md`` and ``out_dir/index.html`` (figures copied to ``out_dir/figures``).

    Links are made relative to ``out_dir``, so the same document is rendered once per location.
    Returns the path of index.html.
    """
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        shutil.rmtree(out_dir / "figures", ignore_errors=True)
        for fig in doc.figures():
            target = out_dir / fig.name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(fig.path, target)
        (out_dir / "report.md").write_text(to_markdown.render(doc, out_dir))
        index = out_dir / "index.html"
        index.write_text(to_html.render(doc, out_dir, embed=embed))
    except OSError as exc:
        raise PipelineError(f"{exc.filename or out_dir}: cannot write the report ({exc.strerror}); "
                            "check free space and permissions") from None
    return index
