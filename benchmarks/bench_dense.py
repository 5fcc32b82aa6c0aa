"""The dense morph: registration time, and morph.at(t) next to a numpy copy of A's points.

Goals (dense-morph issue): the correspondence of the 27k-vertex ICT onto a 10k-30k-vertex face
in at most 15 s on this 2-core machine; ``morph.at(t)`` at most 3x a numpy copy.
"""
from __future__ import annotations

import time

import facecore as fc

from ._timing import against_baseline, table


def pairs():
    """(label, A, B) pairs that exist on this machine (the real faces come from ../shared)."""
    out = [("ada -> bruno", fc.builtin_actor("ada"), fc.builtin_actor("bruno"))]
    names = fc.builtin_actors()
    if "ict" in names and "lee" in names:
        out.append(("ict -> lee", fc.builtin_actor("ict"), fc.builtin_actor("lee")))
    return out


def run() -> str:
    rows = []
    for label, a, b in pairs():
        start = time.perf_counter()
        morph = fc.Morph(a, b)
        seconds = time.perf_counter() - start
        t_at, t_copy = against_baseline(lambda: morph.at(0.3), a.points.copy, repeat=9)
        rows.append([label, a.n_vertices, b.n_vertices, seconds, t_at * 1e3, t_copy * 1e3, t_at / t_copy])
    return table("Dense morph: correspondence (s) and morph.at(0.3) vs a numpy copy of A's points (ms)",
                 ["pair", "V_A", "V_B", "correspondence s", "at(t) ms", "copy ms", "x copy"], rows)


if __name__ == "__main__":
    print(run())
