"""A study report a person can read: one self-contained HTML page.

``railmj report DIR`` reads the output folder of a study (``railmj optimise --out``:
``summary.json``, ``history.csv``, ``best_*.toml``) or of an assessment (``railmj
assess --out``: ``assessment.json``, ``assessment.npz``) and writes one HTML page with
its tables and its figures, the figures embedded as base64 PNG images and also written
beside the page as PNG files. The page needs nothing else: no server, no script, no
style sheet or font from elsewhere; it opens from disk in any browser.

A study's page holds the ranking of its searches, their stop reasons, the convergence
of each search (best feasible objective against evaluations), the parameters of the best
designs, every other table of the summary (any list of records is rendered as a table,
so the tables a sweep or trade-off job adds appear without code of their own) and, for a
sweep, the objective and the assessed values against the swept value.

An assessment's page holds every check with its value, limit, ratio and verdict, and
the figures of its cases: RMS against speed, PSD, spectrograms, the peak distribution
with the acceptance line, Y/Q through the curve transition, the track-shift force's
sliding mean across the kink, the stability sliding RMS and Tγ per curve radius. A part
that found the design unstable says so instead of showing numbers.

The figures need matplotlib (the ``viz`` extra); without it the command says so and
stops (exit 2).

The package's modules: :mod:`.page` (the page and its HTML helpers), :mod:`.study` (a
study's page), :mod:`.assessment` (an assessment's page) with :mod:`.sections` (its
sections, one per case) and :mod:`.build` (:func:`build_report`).
"""

from __future__ import annotations

from railmj.io.report.build import build_report
from railmj.io.report.page import MissingDependencyError

__all__ = ["MissingDependencyError", "build_report"]
