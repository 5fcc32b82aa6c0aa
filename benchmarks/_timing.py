"""Timing helpers for the benchmarks: best-of-N wall time and a plain-text table."""
from __future__ import annotations

import time


def best_time(function, repeat: int = 7, number: int = 1) -> float:
    """The fastest of ``repeat`` runs of ``number`` calls, in seconds per call."""
    function()  # warm caches and lazy imports
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            function()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def against_baseline(function, baseline, repeat: int = 7) -> tuple[float, float]:
    """Best times of ``function`` and ``baseline``, measured alternately so both see the same
    machine state (allocator, caches, other load): (function seconds, baseline seconds)."""
    function(), baseline()
    best_f = best_b = float("inf")
    for _ in range(repeat):
        for which in (0, 1):
            start = time.perf_counter()
            (function if which == 0 else baseline)()
            elapsed = time.perf_counter() - start
            if which == 0:
                best_f = min(best_f, elapsed)
            else:
                best_b = min(best_b, elapsed)
    return best_f, best_b


def table(title: str, header: list[str], rows: list[list]) -> str:
    cells = [header] + [[f"{c:.3f}" if isinstance(c, float) else str(c) for c in row] for row in rows]
    widths = [max(len(row[i]) for row in cells) for i in range(len(header))]
    line = lambda row: "| " + " | ".join(c.ljust(w) for c, w in zip(row, widths)) + " |"
    rule = "|" + "|".join("-" * (w + 2) for w in widths) + "|"
    return "\n".join([f"### {title}", "", line(cells[0]), rule] + [line(r) for r in cells[1:]]) + "\n"
