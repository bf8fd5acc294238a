"""railmj.networks.layouts: each named layout's printed formula (its ``description``)
is its admittance, for arbitrary element values; the layouts are those of the table in
docs/networks.md; the two-axle defaults are docs/two_axle.md's. (The layouts' hand
formulas, generic networks and refusals: tests/networks/test_network.py.)"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from railmj.networks.layouts import LAYOUTS, layout, layout_names

DOCS = Path(__file__).resolve().parents[2] / "docs"
S = 2j * np.pi * np.array([0.1, 1.0, 4.0, 20.0, 80.0])


def _formula(description: str):
    """The description as a Python expression of ``s`` and the element names."""
    expr = description.replace("^-1", "**-1")
    expr = re.sub(r"\b(\w+) s\b", r"\1*s", expr)  # "bp s" -> "bp*s"
    return compile(expr, description, "eval")


FORMULA_LAYOUTS = [n for n in layout_names() if not n.startswith("GN")]


@pytest.mark.parametrize("name", FORMULA_LAYOUTS)
def test_the_printed_formula_is_the_admittance(name):
    spec = LAYOUTS[name]
    rng = np.random.default_rng(sum(map(ord, name)))
    params = set(spec.defaults) | set(spec.optimisable)
    vals = {p: float(10 ** rng.uniform(2, 6)) for p in params}
    got = layout(name, **vals).admittance(S)
    want = eval(_formula(spec.description), {}, {"s": S, **vals})  # noqa: S307
    np.testing.assert_allclose(got, np.broadcast_to(want, S.shape), rtol=1e-12)


def test_the_layouts_are_the_documented_ones():
    text = (DOCS / "networks.md").read_text(encoding="utf-8")
    table = text.split("## Named layouts", 1)[1].split("\n\n", 2)[1]
    documented = set()
    for row in table.splitlines()[2:]:
        cell = row.split("|")[1]
        for a, b in re.findall(r"`([\w-]+)`(?:–`([\w-]+)`)?", cell):
            documented.add(a)
            if b:  # a range such as `L1`–`L6`
                prefix = a.rstrip("0123456789")
                lo, hi = int(a[len(prefix) :]), int(b[len(prefix) :])
                documented |= {f"{prefix}{i}" for i in range(lo, hi + 1)}
    assert documented == set(layout_names())


def test_two_axle_defaults_are_the_documented_values():
    assert dict(LAYOUTS["Ly1"].defaults) == {"Ky": 2.555e5, "c": 1.51e4}
    assert dict(LAYOUTS["Lx1"].defaults) == {"Kx": 1.0e6, "csx": 4.0e3}
    y = layout("Ly1").admittance(S)
    np.testing.assert_allclose(y, 2.555e5 / S + 1.51e4, rtol=1e-14)
