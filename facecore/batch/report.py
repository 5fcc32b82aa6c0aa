"""The end-of-batch report: ``report.csv`` and ``report.html`` in the outputs folder, one row
per item of the manifest (status, seconds, error, figures, thumbnail)."""
from __future__ import annotations

import csv
import html
import io
from pathlib import Path

from ..files.atomic import atomic_write
from .manifest import Manifest
from .spec import Spec

FIXED = ("id", "status", "seconds", "error", "thumbnail")


def rows(manifest: Manifest) -> tuple[list[str], list[dict]]:
    """(columns, one dict per item sorted by id): the fixed columns then every figure's name."""
    records = [manifest.records[k] for k in sorted(manifest.records)]
    figures = sorted({name for r in records for name in (r.get("metrics") or {})})
    table = []
    for r in records:
        row = {name: r.get(name) for name in FIXED}
        row.update({name: (r.get("metrics") or {}).get(name) for name in figures})
        table.append(row)
    return list(FIXED) + figures, table


def write_report(spec: Spec, manifest: Manifest) -> Path | None:
    """Write report.csv and report.html; the HTML's path (None when nothing is recorded)."""
    if not manifest.records:
        return None
    columns, table = rows(manifest)
    text = io.StringIO()
    writer = csv.DictWriter(text, columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(table)
    atomic_write(spec.output / "report.csv", text.getvalue().encode())

    done = sum(r["status"] == "done" for r in table)
    head = "".join(f"<th>{html.escape(c)}</th>" for c in columns if c != "thumbnail")
    body = []
    for row in table:
        thumb = row["thumbnail"]
        cells = [f'<td><img src="{html.escape(thumb, quote=True)}" loading="lazy"></td>' if thumb else "<td></td>"]
        for c in columns:
            if c == "thumbnail":
                continue
            value = row[c]
            cls = f' class="{row["status"]}"' if c == "status" else ""
            cells.append(f"<td{cls}>{'' if value is None else html.escape(_show(value))}</td>")
        body.append(f"<tr>{''.join(cells)}</tr>")
    page = f"""<!doctype html>
<html><head><meta charset="utf-8"><title>facecore batch: {html.escape(spec.kind)}</title>
<style>body{{font-family:sans-serif}} table{{border-collapse:collapse}} td,th{{border:1px solid #ccc;padding:2px 6px;
font-size:12px}} img{{height:64px}} .failed{{background:#fbb}} .done{{background:#cfc}}</style></head><body>
<h1>{html.escape(spec.kind)}: {done} done, {len(table) - done} failed, {len(table)} items</h1>
<p>spec: {html.escape(str(spec.source or ''))} &middot; outputs: {html.escape(str(spec.output))}</p>
<table><tr><th>thumbnail</th>{head}</tr>
{chr(10).join(body)}
</table></body></html>
"""
    return atomic_write(spec.output / "report.html", page.encode())


def _show(value) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)
