r"""Hand-derived admittances and state-space forms of the suspension networks.

Conventions
-----------
A network is a two-terminal (one-port) mechanical element between terminal ``a`` and
terminal ``b``.  Its relative displacement is ``x = x_a - x_b`` and its force ``F`` is
the force it applies to terminal ``b`` (``-F`` acts on terminal ``a``), so a spring
gives ``F = k x`` and pulls the terminals together.

* Admittance ``Y(s) = F(s) / (s X(s))`` (force per relative velocity), composed with the
  force-current analogy: spring ``k/s``, damper ``c``, inerter ``b s``; parallel
  elements add admittances, series elements add reciprocals.
* Displacement impedance ``Z(s) = s Y(s) = F(s) / X(s)``.
* Any element value may be ``0`` (open branch: an element that transmits no force) or
  ``numpy.inf`` (rigid: the element is short-circuited).  The network is reduced
  structurally before it is evaluated, so the limits are exact, not approximated by
  large/small numbers.

Layouts (``params`` keys in brackets; ``a`` and ``b`` terminals; ``--`` series,
``||`` parallel)::

    Ly1  [Ky, c]             Ky || c
    Ly2  [Ky, c, bp]         Ky || c || bp
    Ly3  [Ky, k, c]          Ky || (k -- c)
    Ly4  [Ky, k, c, bp]      Ky || (k -- c) || bp
    Ly5  [Ky, k, c, b]       Ky || (k -- c -- b)
    Ly6  [Ky, k, c, b, bp]   Ky || (k -- c -- b) || bp
    Lx1  [Kx, csx]           Kx || csx
    Lx2  [Kx, ksx, csx]      Kx || (ksx -- csx)                      (HALL bush)
    L1..L6 [ky, cs, ks, bs, bs2]  as Ly1..Ly6 with Ky->ky, c->cs, k->ks and
                             bp->bs (L2, L4), b->bs (L5), b->bs, bp->bs2 (L6)
    S1   [kby, cby, k1y]     kby || (cby -- k1y)
    S3   [kby, k1y, cby, bby] kby || (k1y -- (cby || bby))
    SX1  [kbx, cbx, kcx]     kbx || (cbx -- kcx)          (four-axle longitudinal bush)
    spring         [k]       k
    spring-damper  [k, c]    k || c
    maxwell        [k, c]    k -- c                       (e.g. a yaw damper)
    GN1  [k1, k2, k3, k4, c, b, Kstatic=0]
                             Kstatic || k2 || ( k3 -- [ (k4 -- c) || (k1 -- b) ] )
    GN2  [k1, k2, k3, k4, c, b, Kstatic=0]
                             Kstatic || ( k1 -- { k4 || [ (k3 || c) -- (k2 || b) ] } )

GN1 (damper and inerter in two parallel branches)::

           +----------------------- k2 -----------------------+
           |                                                  |
    a o----+                      +---- k4 ---- c ----+       +----o b
           |                      |                   |       |
           +--------- k3 ---------+                   +-------+
                                  |                   |
                                  +---- k1 ---- b ----+

GN2 (damper and inerter in one series branch; the topological dual of GN1)::

                          +------------------ k4 ------------------+
                          |                                        |
    a o------ k1 ---------+      +-- k3 --+       +-- k2 --+       +----o b
                          |      |        |       |        |       |
                          +------+        +-------+        +-------+
                                 |        |       |        |
                                 +-- c ---+       +-- b ---+

Exact admittances of these circuits (finite, non-zero springs)::

    GN1:  Y = k2/s + (c + b s + b c (1/k1 + 1/k4) s^2)
                     / (1 + c (1/k3 + 1/k4) s + b (1/k1 + 1/k3) s^2
                          + b c (1/(k1 k4) + 1/(k1 k3) + 1/(k3 k4)) s^3)
    GN2:  Y = N / (s (D + N/k1)),
          N = b c s^3 + b (k3 + k4) s^2 + c (k2 + k4) s + (k2 k3 + k2 k4 + k3 k4),
          D = b s^2 + c s + k2 + k3.

Written with the same normalisation as the published formulas of ``networks.md``
(GN1 over ``s Dd``, GN2 as ``N / (s (D + N/k1))``), the published formulas are exactly
these expressions with every term that contains a product of two or more spring
parameters (counting ``1/k`` as one) deleted.  They are therefore exact in all eight
collapses onto a one-spring, one-damper, one-inerter layout (see
:func:`gn_collapse_table`; checked by the tests) and wrong otherwise: e.g. with k1, k3,
k4 finite the published GN1 tends to a constant instead of a spring ``~1/s`` at high
frequency, and the published GN2 has zero static stiffness whenever ``k2 + k3 > 0``,
whereas the circuit's static stiffness is ``k1`` in series with
``k4 + k2 k3 / (k2 + k3)``.  The published formulas cannot tell where
the springs of a multi-spring branch sit (e.g. k1 in series with the whole of GN2, or
only with the c-b chain, give the same truncated formula); the circuits above are the
choice made here: GN2 is the topological dual of GN1.  See
:func:`gn_published_admittance`.

State-space convention
----------------------
:func:`state_space` returns ``NetworkSS(A, B, C, D)`` describing::

    F(t) = D[0] x(t) + D[1] x'(t) + D[2] x''(t) + C @ z(t)
    z'(t) = A @ z(t) + B * x(t)

with ``z`` the ``n`` internal states (``A`` is ``(n, n)``, ``B`` and ``C`` are 1-D of
length ``n``).  Hence ``Z(s) = s Y(s) = D[0] + D[1] s + D[2] s^2 + C (sI - A)^-1 B``.
``D[1]`` is a damper and ``D[2]`` an inerter acting directly across the terminals
(they go into the damping and mass matrices of a host model); the internal dynamics are
driven by the relative displacement only, never by its derivatives.  For the named
layouts with all values finite and positive the states are physical:

* Maxwell branch ``k -- c`` (Ly3, Ly4, L3, L4, Lx2, S1, SX1, maxwell): ``z = [q]``,
  the damper stroke; ``q' = (k/c)(x - q)``, branch force ``k (x - q)``.
* ``spring`` and ``spring-damper`` have no internal state (``D = [k, c, 0]``).
* ``k -- c -- b`` (Ly5, Ly6, L5, L6): ``z = [q1, w]``, with ``q1`` the displacement of
  the spring/damper node relative to terminal b and ``w`` the velocity of the
  damper/inerter node relative to terminal b; ``q1' = w + (k/c)(x - q1)``,
  ``w' = (k/b)(x - q1)``, branch force ``k (x - q1)``.
* ``k -- (c || b)`` (S3): ``z = [q, w]``, node displacement and velocity;
  ``q' = w``, ``w' = (k (x - q) - c w)/b``.

Otherwise (GN1, GN2, or any 0/inf element) the realisation is a balanced controllable
canonical form of the reduced circuit's exact rational impedance (common factors
cancelled, so it is minimal).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

import numpy as np
import numpy.polynomial.polynomial as npoly
import scipy.linalg

__all__ = [
    "ALL_LAYOUTS",
    "FOUR_AXLE_LAYOUTS",
    "LAYOUTS",
    "ONE_K_ONE_C_ONE_B",
    "NetworkSS",
    "admittance",
    "classify",
    "describe",
    "gn_collapse_table",
    "gn_published_admittance",
    "gn_rational_admittance",
    "impedance",
    "reduce_network",
    "ss_impedance",
    "state_space",
    "static_stiffness",
]

# ----------------------------------------------------------------------------------
# Circuit definitions.  Unreduced nodes: ("k"|"c"|"b", param_name) or
# ("ser"|"par", child, child, ...).
# ----------------------------------------------------------------------------------


def _k(name: str) -> tuple:
    return ("k", name)


def _c(name: str) -> tuple:
    return ("c", name)


def _b(name: str) -> tuple:
    return ("b", name)


def _ser(*children: tuple) -> tuple:
    return ("ser", *children)


def _par(*children: tuple) -> tuple:
    return ("par", *children)


def _ly(K: str, k: str, c: str, b: str, bp: str) -> dict[str, tuple]:
    return {
        "1": _par(_k(K), _c(c)),
        "2": _par(_k(K), _c(c), _b(bp)),
        "3": _par(_k(K), _ser(_k(k), _c(c))),
        "4": _par(_k(K), _ser(_k(k), _c(c)), _b(bp)),
        "5": _par(_k(K), _ser(_k(k), _c(c), _b(b))),
        "6": _par(_k(K), _ser(_k(k), _c(c), _b(b)), _b(bp)),
    }


_CIRCUITS: dict[str, tuple] = {}
for _i, _tree in _ly("Ky", "k", "c", "b", "bp").items():
    _CIRCUITS["Ly" + _i] = _tree
_lm = _ly("ky", "ks", "cs", "bs", "bs")
_lm["6"] = _par(_k("ky"), _ser(_k("ks"), _c("cs"), _b("bs")), _b("bs2"))
for _i, _tree in _lm.items():
    _CIRCUITS["L" + _i] = _tree
_CIRCUITS["Lx1"] = _par(_k("Kx"), _c("csx"))
_CIRCUITS["Lx2"] = _par(_k("Kx"), _ser(_k("ksx"), _c("csx")))
_CIRCUITS["S1"] = _par(_k("kby"), _ser(_c("cby"), _k("k1y")))
_CIRCUITS["S3"] = _par(_k("kby"), _ser(_k("k1y"), _par(_c("cby"), _b("bby"))))
_CIRCUITS["GN1"] = _par(
    _k("Kstatic"),
    _k("k2"),
    _ser(_k("k3"), _par(_ser(_k("k4"), _c("c")), _ser(_k("k1"), _b("b")))),
)
_CIRCUITS["GN2"] = _par(
    _k("Kstatic"),
    _ser(_k("k1"), _par(_k("k4"), _ser(_par(_k("k3"), _c("c")), _par(_k("k2"), _b("b"))))),
)

#: Names of the two-axle, two-mass and generic layouts (the original set).
LAYOUTS: tuple[str, ...] = tuple(_CIRCUITS)

# Four-axle vehicle (docs/four_axle.md): longitudinal bush and the single-element sites.
# Kept out of LAYOUTS, whose users iterate over it with the Ly/L/S/GN parameter keys.
_CIRCUITS["SX1"] = _par(_k("kbx"), _ser(_c("cbx"), _k("kcx")))
_CIRCUITS["spring"] = _k("k")
_CIRCUITS["spring-damper"] = _par(_k("k"), _c("c"))
_CIRCUITS["maxwell"] = _ser(_k("k"), _c("c"))

#: Layouts of the four-axle vehicle's default sites that are not in :data:`LAYOUTS`.
FOUR_AXLE_LAYOUTS: tuple[str, ...] = ("SX1", "spring", "spring-damper", "maxwell")

#: Every layout the functions of this module accept.
ALL_LAYOUTS: tuple[str, ...] = LAYOUTS + FOUR_AXLE_LAYOUTS

_OPTIONAL_DEFAULTS: dict[str, float] = {"Kstatic": 0.0}

_OPEN: tuple = ("open",)
_SHORT: tuple = ("short",)


def _param_names(node: tuple) -> set[str]:
    if node[0] in ("k", "c", "b"):
        return {node[1]}
    out: set[str] = set()
    for child in node[1:]:
        out |= _param_names(child)
    return out


def _value(params: Mapping[str, float], name: str, layout: str) -> float:
    if name in params:
        v = float(params[name])
    elif name in _OPTIONAL_DEFAULTS:
        v = _OPTIONAL_DEFAULTS[name]
    else:
        raise KeyError(f"layout {layout!r} needs parameter {name!r}")
    if not v >= 0.0:  # also rejects nan
        raise ValueError(f"parameter {name!r} of {layout!r} must be >= 0, got {v}")
    return v


def _circuit(layout: str) -> tuple:
    try:
        return _CIRCUITS[layout]
    except KeyError:
        known = ", ".join(ALL_LAYOUTS)
        raise ValueError(f"unknown layout {layout!r}; known: {known}") from None


# ----------------------------------------------------------------------------------
# Structural reduction.  Reduced nodes: ("k"|"c"|"b", value, label),
# ("ser"|"par", (children...)), _OPEN or _SHORT.
# ----------------------------------------------------------------------------------


def _merge_label(op: str, labels: list[str]) -> str:
    return f"{op}({','.join(labels)})"


def _reduce(node: tuple, params: Mapping[str, float], layout: str) -> tuple:
    kind = node[0]
    if kind in ("k", "c", "b"):
        v = _value(params, node[1], layout)
        if v == 0.0:
            return _OPEN
        if np.isinf(v):
            return _SHORT
        return (kind, v, node[1])
    children = [_reduce(ch, params, layout) for ch in node[1:]]
    flat: list[tuple] = []
    if kind == "ser":
        if any(ch is _OPEN for ch in children):
            return _OPEN
        children = [ch for ch in children if ch is not _SHORT]
        for ch in children:
            flat.extend(ch[1] if ch[0] == "ser" else [ch])
        if not flat:
            return _SHORT
    else:
        if any(ch is _SHORT for ch in children):
            return _SHORT
        children = [ch for ch in children if ch is not _OPEN]
        for ch in children:
            flat.extend(ch[1] if ch[0] == "par" else [ch])
        if not flat:
            return _OPEN
    # merge like elements (springs with springs, ...) in the same series/parallel group
    merged: list[tuple] = []
    for el in ("k", "c", "b"):
        same = [ch for ch in flat if ch[0] == el]
        if len(same) == 1:
            merged.append(same[0])
        elif same:
            vals = np.array([ch[1] for ch in same])
            # admittance-like constants add in parallel and add reciprocally in series
            v = float(vals.sum()) if kind == "par" else float(1.0 / np.sum(1.0 / vals))
            merged.append((el, v, _merge_label(kind, [ch[2] for ch in same])))
    merged.extend(ch for ch in flat if ch[0] in ("ser", "par"))
    if len(merged) == 1:
        return merged[0]
    return (kind, tuple(merged))


def reduce_network(layout: str, params: Mapping[str, float]) -> tuple:
    """Structurally reduce a layout for the given element values.

    Parameters
    ----------
    layout : str
        Layout name (see :data:`ALL_LAYOUTS`).
    params : mapping of str to float
        Element values; 0 opens an element, ``numpy.inf`` makes it rigid.

    Returns
    -------
    tuple
        The reduced circuit: ``("k"|"c"|"b", value, label)`` leaves,
        ``("ser"|"par", children)`` groups (flattened, like elements in one group
        merged), or ``("open",)`` / ``("short",)``.
    """
    return _reduce(_circuit(layout), params, layout)


def describe(tree: tuple) -> str:
    """Readable form of a reduced circuit, e.g. ``par(k2,ser(k3,c))``."""
    if tree[0] in ("open", "short"):
        return tree[0]
    if tree[0] in ("k", "c", "b"):
        return tree[2]
    return f"{tree[0]}({','.join(describe(ch) for ch in tree[1])})"


def _eval_tree(tree: tuple, s: np.ndarray) -> np.ndarray:
    kind = tree[0]
    if kind == "k":
        return tree[1] / s
    if kind == "c":
        return np.full_like(s, tree[1])
    if kind == "b":
        return tree[1] * s
    vals = [_eval_tree(ch, s) for ch in tree[1]]
    if kind == "par":
        return np.sum(vals, axis=0)
    return 1.0 / np.sum([1.0 / v for v in vals], axis=0)


def admittance(layout: str, params: Mapping[str, float], s: Any) -> np.ndarray:
    """Admittance ``Y(s)`` = force / relative velocity of a layout.

    Parameters
    ----------
    layout : str
        One of :data:`ALL_LAYOUTS` (Ly1..Ly6, Lx1, Lx2, L1..L6, S1, S3, GN1, GN2, SX1,
        spring, spring-damper, maxwell).
    params : mapping of str to float
        Element values in N/m, N s/m, kg (see the module docstring for the keys of
        each layout).  Extra keys are ignored.  Any value may be 0 (open) or
        ``numpy.inf`` (rigid).
    s : array_like of complex
        Laplace variable(s), rad/s; must be non-zero.

    Returns
    -------
    numpy.ndarray
        Complex admittance in N s/m, same shape as ``s``; ``inf`` if the network is
        rigid, 0 if it is open.
    """
    s_arr = np.asarray(s, dtype=complex)
    tree = reduce_network(layout, params)
    if tree is _OPEN:
        return np.zeros_like(s_arr)
    if tree is _SHORT:
        return np.full_like(s_arr, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        return _eval_tree(tree, s_arr)


def impedance(layout: str, params: Mapping[str, float], s: Any) -> np.ndarray:
    """Displacement impedance ``Z(s) = s Y(s)`` (force / relative displacement), N/m."""
    s_arr = np.asarray(s, dtype=complex)
    return s_arr * admittance(layout, params, s_arr)


# ----------------------------------------------------------------------------------
# One-spring, one-damper, one-inerter layouts (hand-written admittances)
# ----------------------------------------------------------------------------------

#: The eight series-parallel one-spring, one-damper, one-inerter layouts:
#: name -> ``f(k, c, b, s)`` returning the admittance.  ``--`` is written ``-``.
ONE_K_ONE_C_ONE_B: dict[str, Callable[[float, float, float, np.ndarray], np.ndarray]] = {
    "k||c||b": lambda k, c, b, s: k / s + c + b * s,
    "k-c-b": lambda k, c, b, s: 1.0 / (s / k + 1.0 / c + 1.0 / (b * s)),
    "k||(c-b)": lambda k, c, b, s: k / s + 1.0 / (1.0 / c + 1.0 / (b * s)),
    "c||(k-b)": lambda k, c, b, s: c + 1.0 / (s / k + 1.0 / (b * s)),
    "b||(k-c)": lambda k, c, b, s: b * s + 1.0 / (s / k + 1.0 / c),
    "k-(c||b)": lambda k, c, b, s: 1.0 / (s / k + 1.0 / (c + b * s)),
    "c-(k||b)": lambda k, c, b, s: 1.0 / (1.0 / c + 1.0 / (k / s + b * s)),
    "b-(k||c)": lambda k, c, b, s: 1.0 / (1.0 / (b * s) + 1.0 / (k / s + c)),
}


def _leaf_counts(tree: tuple) -> dict[str, int]:
    counts = {"k": 0, "c": 0, "b": 0}
    if tree[0] in counts:
        counts[tree[0]] += 1
    elif tree[0] in ("ser", "par"):
        for ch in tree[1]:
            for key, n in _leaf_counts(ch).items():
                counts[key] += n
    return counts


def classify(tree: tuple) -> str | None:
    """Name of the 1k1c1b layout of a reduced circuit, or None if it is not one.

    Parameters
    ----------
    tree : tuple
        Output of :func:`reduce_network`.

    Returns
    -------
    str or None
        A key of :data:`ONE_K_ONE_C_ONE_B`.
    """
    if tree[0] not in ("ser", "par") or _leaf_counts(tree) != {"k": 1, "c": 1, "b": 1}:
        return None
    order = {"k": 0, "c": 1, "b": 2}
    leaves = sorted((ch[0] for ch in tree[1] if ch[0] in order), key=order.get)
    groups = [ch for ch in tree[1] if ch[0] in ("ser", "par")]
    if not groups:
        return "k||c||b" if tree[0] == "par" else "k-c-b"
    inner = sorted((ch[0] for ch in groups[0][1]), key=order.get)
    if tree[0] == "par":
        return f"{leaves[0]}||({inner[0]}-{inner[1]})"
    return f"{leaves[0]}-({inner[0]}||{inner[1]})"


def _single_values(tree: tuple) -> dict[str, float]:
    out: dict[str, float] = {}
    if tree[0] in ("k", "c", "b"):
        out[tree[0]] = tree[1]
    elif tree[0] in ("ser", "par"):
        for ch in tree[1]:
            out.update(_single_values(ch))
    return out


def _single_labels(tree: tuple) -> dict[str, str]:
    out: dict[str, str] = {}
    if tree[0] in ("k", "c", "b"):
        out[tree[0]] = tree[2]
    elif tree[0] in ("ser", "par"):
        for ch in tree[1]:
            out.update(_single_labels(ch))
    return out


def gn_collapse_table() -> list[dict[str, Any]]:
    """Layouts reached by the generic networks when springs are set to 0 or infinity.

    Every combination of ``k1..k4`` in {finite value, 0, inf} is reduced
    structurally; the meaningful ones (the network is neither open nor rigid and still
    contains the damper and the inerter) are listed.

    Returns
    -------
    list of dict
        One entry per meaningful combination, with keys

        ``network``   ``"GN1"`` or ``"GN2"``;
        ``pattern``   dict ``{"k1": "value" | 0.0 | inf, ...}``;
        ``topology``  reduced circuit, e.g. ``"ser(k3,par(c,b))"``;
        ``layout``    key of :data:`ONE_K_ONE_C_ONE_B` or None (more than one spring
                      survives);
        ``spring``    label of the surviving (equivalent) spring when ``layout`` is
                      set, else None;
        ``admittance`` for a named layout, ``f(params, s)`` evaluating the hand-written
                      expression of that layout with the values in ``params`` (``c``,
                      ``b`` and the surviving spring), else None.

        In each of these eight collapses the published ``networks.md`` formula is
        exact.  GN1 yields ``k||c||b`` (k2), ``k-(c||b)`` (k3), ``b||(k-c)`` (k4) and
        ``c||(k-b)`` (k1); GN2 yields ``k-c-b`` (k1), ``k||(c-b)`` (k4),
        ``b-(k||c)`` (k3) and ``c-(k||b)`` (k2): all eight layouts.
    """
    table: list[dict[str, Any]] = []
    states: tuple[Any, ...] = ("value", 0.0, np.inf)
    for network in ("GN1", "GN2"):
        for combo in itertools.product(states, repeat=4):
            pattern = {f"k{i + 1}": v for i, v in enumerate(combo)}
            probe = {key: (1.0 if v == "value" else v) for key, v in pattern.items()}
            probe.update(c=1.0, b=1.0)
            tree = reduce_network(network, probe)
            if tree[0] in ("open", "short"):
                continue
            counts = _leaf_counts(tree)
            if counts["c"] == 0 or counts["b"] == 0:
                continue
            layout = classify(tree)
            entry: dict[str, Any] = {
                "network": network,
                "pattern": pattern,
                "topology": describe(tree),
                "layout": layout,
                "spring": _single_labels(tree)["k"] if layout else None,
                "admittance": None,
            }
            if layout is not None:
                entry["admittance"] = _collapsed_admittance(network, pattern, layout)
            table.append(entry)
    return table


def _collapsed_admittance(
    network: str, pattern: Mapping[str, Any], layout: str
) -> Callable[[Mapping[str, float], Any], np.ndarray]:
    def f(params: Mapping[str, float], s: Any) -> np.ndarray:
        p = dict(params)
        for key, v in pattern.items():
            if v != "value":
                p[key] = v
        vals = _single_values(reduce_network(network, p))
        s_arr = np.asarray(s, dtype=complex)
        return ONE_K_ONE_C_ONE_B[layout](vals["k"], vals["c"], vals["b"], s_arr)

    return f


def gn_rational_admittance(network: str, params: Mapping[str, float], s: Any) -> np.ndarray:
    """Closed-form admittance of GN1/GN2 (finite, positive springs only).

    This is the exact admittance of the circuits in the module docstring, written as a
    rational function; it is an independent check of :func:`admittance`.

    Parameters
    ----------
    network : {"GN1", "GN2"}
    params : mapping
        ``k1..k4, c, b`` (finite, > 0) and optional ``Kstatic``.
    s : array_like of complex

    Returns
    -------
    numpy.ndarray
        Complex admittance, N s/m.
    """
    s = np.asarray(s, dtype=complex)
    k1, k2, k3, k4 = (float(params[f"k{i}"]) for i in range(1, 5))
    c, b = float(params["c"]), float(params["b"])
    kst = float(params.get("Kstatic", 0.0))
    if network == "GN1":
        num = c + b * s + b * c * (1 / k1 + 1 / k4) * s**2
        den = (
            1
            + c * (1 / k3 + 1 / k4) * s
            + b * (1 / k1 + 1 / k3) * s**2
            + b * c * (1 / (k1 * k4) + 1 / (k1 * k3) + 1 / (k3 * k4)) * s**3
        )
        return (kst + k2) / s + num / den
    if network == "GN2":
        n = b * c * s**3 + b * (k3 + k4) * s**2 + c * (k2 + k4) * s + (k2 * k3 + k2 * k4 + k3 * k4)
        d = b * s**2 + c * s + k2 + k3
        return kst / s + n / (s * (d + n / k1))
    raise ValueError(f"unknown generic network {network!r}")


def gn_published_admittance(network: str, params: Mapping[str, float], s: Any) -> np.ndarray:
    """The GN1/GN2 formulas exactly as printed in ``networks.md`` (for comparison only).

    ``1/k`` with ``k = inf`` evaluates to 0, so patterns whose zero springs appear only
    in numerators (GN1: k2; GN2: k2, k3, k4) can be evaluated directly.  The formulas
    are exact in the eight single-spring collapses of :func:`gn_collapse_table` but not
    in general (see the module docstring); ``Kstatic`` is not included.
    """
    s = np.asarray(s, dtype=complex)
    k1, k2, k3, k4 = (float(params[f"k{i}"]) for i in range(1, 5))
    c, b = float(params["c"]), float(params["b"])
    with np.errstate(divide="ignore"):
        i1, i3, i4 = (1.0 / np.float64(k) for k in (k1, k3, k4))
    if network == "GN1":
        num = b * c * (i1 + i4) * s**3 + b * s**2 + c * s + k2
        den = b * (i1 + i3) * s**3 + c * (i4 + i3) * s**2 + s
        return num / den
    if network == "GN2":
        num = b * c * s**2 + b * (k3 + k4) * s + c * (k2 + k4)
        den = b * c * i1 * s**3 + b * s**2 + c * s + k2 + k3
        return num / den
    raise ValueError(f"unknown generic network {network!r}")


# ----------------------------------------------------------------------------------
# State space
# ----------------------------------------------------------------------------------


class NetworkSS(NamedTuple):
    """State-space form of a network (see the module docstring).

    ``F = D[0] x + D[1] x' + D[2] x'' + C @ z`` and ``z' = A @ z + B x``.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray


def ss_impedance(ss: NetworkSS, s: Any) -> np.ndarray:
    """Evaluate ``Z(s) = D0 + D1 s + D2 s^2 + C (sI - A)^-1 B`` of a :class:`NetworkSS`."""
    s_arr = np.asarray(s, dtype=complex)
    out = ss.D[0] + ss.D[1] * s_arr + ss.D[2] * s_arr**2
    n = ss.A.shape[0]
    if n == 0:
        return out
    flat = s_arr.reshape(-1)
    g = np.array([ss.C @ np.linalg.solve(si * np.eye(n) - ss.A, ss.B) for si in flat])
    return out + g.reshape(s_arr.shape)


def _rational(tree: tuple) -> tuple[np.ndarray, np.ndarray]:
    """Admittance of a reduced tree as (num, den), ascending polynomial coefficients."""
    kind = tree[0]
    if kind == "k":
        return np.array([tree[1]]), np.array([0.0, 1.0])
    if kind == "c":
        return np.array([tree[1]]), np.array([1.0])
    if kind == "b":
        return np.array([0.0, tree[1]]), np.array([1.0])
    parts = [_rational(ch) for ch in tree[1]]
    n, d = parts[0]
    for n2, d2 in parts[1:]:
        if kind == "par":
            n, d = (
                npoly.polyadd(npoly.polymul(n, d2), npoly.polymul(n2, d)),
                npoly.polymul(d, d2),
            )
        else:
            n, d = (
                npoly.polymul(n, n2),
                npoly.polyadd(npoly.polymul(d, n2), npoly.polymul(d2, n)),
            )
    return n, d


def _trim(p: np.ndarray) -> np.ndarray:
    p = np.asarray(p, dtype=float)
    scale = np.max(np.abs(p)) if p.size else 0.0
    while p.size > 1 and abs(p[-1]) <= 1e-14 * scale:
        p = p[:-1]
    return p


def _cancel(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cancel exact factors of s and numerically common roots."""
    num, den = _trim(num), _trim(den)
    while num.size > 1 and den.size > 1 and num[0] == 0.0 and den[0] == 0.0:
        num, den = num[1:], den[1:]
    if num.size < 2 or den.size < 2:
        return num, den
    rn, rd = list(npoly.polyroots(num)), list(npoly.polyroots(den))
    changed = False
    for r in list(rd):
        if not rn:
            break
        dist = [abs(r - q) for q in rn]
        j = int(np.argmin(dist))
        if dist[j] <= 1e-8 * max(1.0, abs(r)):
            rn.pop(j)
            rd.remove(r)
            changed = True
    if changed:
        num = num[-1] * np.real(npoly.polyfromroots(rn)) if rn else num[-1:] * 1.0
        den = den[-1] * np.real(npoly.polyfromroots(rd)) if rd else den[-1:] * 1.0
    return num, den


def _ss_from_tree(tree: tuple) -> NetworkSS:
    n_y, d_y = _rational(tree)
    num, den = _cancel(npoly.polymul(n_y, [0.0, 1.0]), d_y)  # Z = s Y
    num, den = num / den[-1], den / den[-1]
    q, r = npoly.polydiv(num, den)
    q = _trim(q)
    if q.size > 3:
        raise ValueError("impedance grows faster than s^2: not a passive network")
    D = np.zeros(3)
    D[: q.size] = q
    n = den.size - 1
    if n == 0:
        return NetworkSS(np.zeros((0, 0)), np.zeros(0), np.zeros(0), D)
    A = np.zeros((n, n))
    A[np.arange(n - 1), np.arange(1, n)] = 1.0
    A[-1, :] = -den[:n]
    B = np.zeros(n)
    B[-1] = 1.0
    C = np.zeros(n)
    r = np.atleast_1d(r)
    C[: min(r.size, n)] = r[:n]
    A_bal, T = scipy.linalg.matrix_balance(A, permute=False)
    t = np.diag(T)
    return NetworkSS(A_bal, B / t, C * t, D)


_MAXWELL = {
    "Ly3": ("Ky", "k", "c", None),
    "Ly4": ("Ky", "k", "c", "bp"),
    "L3": ("ky", "ks", "cs", None),
    "L4": ("ky", "ks", "cs", "bs"),
    "Lx2": ("Kx", "ksx", "csx", None),
    "S1": ("kby", "k1y", "cby", None),
    "SX1": ("kbx", "kcx", "cbx", None),
}
_KCB = {
    "Ly5": ("Ky", "k", "c", "b", None),
    "Ly6": ("Ky", "k", "c", "b", "bp"),
    "L5": ("ky", "ks", "cs", "bs", None),
    "L6": ("ky", "ks", "cs", "bs", "bs2"),
}
_KC = {
    "Ly1": ("Ky", "c", None),
    "Ly2": ("Ky", "c", "bp"),
    "L1": ("ky", "cs", None),
    "L2": ("ky", "cs", "bs"),
    "Lx1": ("Kx", "csx", None),
    "spring-damper": ("k", "c", None),
}


def _hand_ss(layout: str, params: Mapping[str, float]) -> NetworkSS | None:
    names = sorted(_param_names(_circuit(layout)))
    vals = {nm: _value(params, nm, layout) for nm in names}
    if not all(0.0 < v < np.inf for v in vals.values()):
        return None
    e = np.zeros((0, 0))
    if layout in _KC:
        K, c, bp = _KC[layout]
        D = np.array([vals[K], vals[c], vals.get(bp, 0.0)])
        return NetworkSS(e, np.zeros(0), np.zeros(0), D)
    if layout in _MAXWELL:
        K, k, c, bp = _MAXWELL[layout]
        kk, cc = vals[k], vals[c]
        D = np.array([vals[K] + kk, 0.0, vals.get(bp, 0.0)])
        return NetworkSS(np.array([[-kk / cc]]), np.array([kk / cc]), np.array([-kk]), D)
    if layout in _KCB:
        K, k, c, b, bp = _KCB[layout]
        kk, cc, bb = vals[k], vals[c], vals[b]
        A = np.array([[-kk / cc, 1.0], [-kk / bb, 0.0]])
        D = np.array([vals[K] + kk, 0.0, vals.get(bp, 0.0)])
        return NetworkSS(A, np.array([kk / cc, kk / bb]), np.array([-kk, 0.0]), D)
    if layout == "spring":
        return NetworkSS(e, np.zeros(0), np.zeros(0), np.array([vals["k"], 0.0, 0.0]))
    if layout == "maxwell":
        kk, cc = vals["k"], vals["c"]
        D = np.array([kk, 0.0, 0.0])
        return NetworkSS(np.array([[-kk / cc]]), np.array([kk / cc]), np.array([-kk]), D)
    if layout == "S3":
        kk, cc, bb = vals["k1y"], vals["cby"], vals["bby"]
        A = np.array([[0.0, 1.0], [-kk / bb, -cc / bb]])
        D = np.array([vals["kby"] + kk, 0.0, 0.0])
        return NetworkSS(A, np.array([0.0, kk / bb]), np.array([-kk, 0.0]), D)
    return None


def state_space(layout: str, params: Mapping[str, float]) -> NetworkSS:
    """State-space form of a network, driven by the relative displacement.

    Parameters
    ----------
    layout : str
        One of :data:`ALL_LAYOUTS`.
    params : mapping of str to float
        Element values (0 and ``inf`` allowed).

    Returns
    -------
    NetworkSS
        ``(A, B, C, D)`` with ``F = D[0] x + D[1] x' + D[2] x'' + C @ z`` and
        ``z' = A z + B x``, so that ``C (sI-A)^-1 B + D[0] + D[1] s + D[2] s^2`` equals
        ``s Y(s)``.  An open network gives zeros.

    Raises
    ------
    ValueError
        If the network is rigid (a short circuit cannot be written as a force law).
    """
    hand = _hand_ss(layout, params)
    if hand is not None:
        return hand
    tree = reduce_network(layout, params)
    if tree is _OPEN:
        return NetworkSS(np.zeros((0, 0)), np.zeros(0), np.zeros(0), np.zeros(3))
    if tree is _SHORT:
        raise ValueError(f"layout {layout!r} is rigid for these parameters")
    return _ss_from_tree(tree)


def static_stiffness(layout: str, params: Mapping[str, float]) -> float:
    """Static stiffness ``Z(0) = lim_{s->0} s Y(s)`` of a network, N/m.

    For Ly*, L*, Lx*, S*, SX1 this is the parallel static spring (Ky, ky, Kx, kby, kbx);
    ``k`` for ``spring`` and ``spring-damper``, 0 for ``maxwell``; for GN1 and GN2 it
    also includes static paths through k1..k4.
    """
    ss = state_space(layout, params)
    if ss.A.shape[0] == 0:
        return float(ss.D[0])
    return float(ss.D[0] - ss.C @ np.linalg.solve(ss.A, ss.B))
