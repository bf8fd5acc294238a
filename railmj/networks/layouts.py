"""Named suspension layouts (``docs/networks.md``) as ready constructors.

Each layout is a topology plus parameter names, units and (where the reference gives
them) default values. ``layout("Ly4", k=..., c=..., bp=...)`` returns a
:class:`~railmj.networks.network.Network`.

Generic networks
----------------
The reference's GN1/GN2 formulas were damaged in typesetting (they match no
series–parallel circuit of four springs, one damper and one inerter), so the circuits
are defined here, chosen so that with each spring at a value, 0 or ∞ they cover all
eight one-spring, one-damper, one-inerter (1k1c1b) series–parallel layouts:

* **GN1** — damper and inerter in *parallel* branches:
  ``k1 — (k2 ∥ (k3 — b) ∥ (k4 — c))``, in parallel with the static spring ``ky``.
  Collapses to ``k∥c∥b``, ``k — (c∥b)``, ``c ∥ (k — b)``, ``b ∥ (k — c)``.
* **GN2** — damper and inerter in *series*:
  ``k2 ∥ (k1 — (b ∥ k3) — (c ∥ k4))``, in parallel with ``ky``.
  Collapses to ``k — c — b``, ``k ∥ (c — b)``, ``c — (k ∥ b)``, ``b — (k ∥ c)``.

:func:`collapsed_layout` names the 1k1c1b layout a generic network reduced to.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from railmj.core.errors import NetworkError
from railmj.networks.network import Network, damper, inerter, parallel, series, spring

__all__ = ["LAYOUTS", "LayoutSpec", "collapsed_layout", "layout", "layout_names"]


@dataclass(frozen=True)
class LayoutSpec:
    """A named topology; ``defaults`` holds reference values (SI) where known."""

    name: str
    topology: object
    description: str
    defaults: Mapping[str, float]
    optimisable: tuple[str, ...]

    def network(self, **values: float) -> Network:
        vals = {**self.defaults, **values}
        return Network(self.topology, vals, self.name)


def _ly(name, topo, desc, opt, defaults):
    return LayoutSpec(name, topo, desc, defaults, opt)


K, C, B = spring, damper, inerter

# Default element values: Ky, csy of the two-axle vehicle; the two-mass model B's;
# the four-axle bushes'. Layout-specific optimisable values have no reference default and
# must be given (they are what a search finds).
_C = {"Ky": 2.555e5}
_B = {"ky": 2.55e5}

_SPECS = [
    _ly("Ly1", parallel(K("Ky"), C("c")), "Ky/s + c", ("c",), {**_C, "c": 1.51e4}),
    _ly("Ly2", parallel(K("Ky"), C("c"), B("bp")), "Ky/s + c + bp s", ("c", "bp"), _C),
    _ly(
        "Ly3",
        parallel(K("Ky"), series(K("k"), C("c"))),
        "Ky/s + (s/k + 1/c)^-1",
        ("k", "c"),
        _C,
    ),
    _ly(
        "Ly4",
        parallel(K("Ky"), series(K("k"), C("c")), B("bp")),
        "Ky/s + (s/k + 1/c)^-1 + bp s",
        ("k", "c", "bp"),
        _C,
    ),
    _ly(
        "Ly5",
        parallel(K("Ky"), series(K("k"), C("c"), B("b"))),
        "Ky/s + (s/k + 1/c + 1/(b s))^-1",
        ("k", "c", "b"),
        _C,
    ),
    _ly(
        "Ly6",
        parallel(K("Ky"), series(K("k"), C("c"), B("b")), B("bp")),
        "Ky/s + (s/k + 1/c + 1/(b s))^-1 + bp s",
        ("k", "c", "b", "bp"),
        _C,
    ),
    _ly(
        "Lx1",
        parallel(K("Kx"), C("csx")),
        "Kx/s + csx",
        ("Kx", "csx"),
        {"Kx": 1.0e6, "csx": 4.0e3},
    ),
    _ly(
        "Lx2",
        parallel(K("Kx"), series(K("ksx"), C("csx"))),
        "Kx/s + (s/ksx + 1/csx)^-1",
        ("Kx", "ksx", "csx"),
        {"Kx": 1.0e6, "csx": 4.0e3},
    ),
    # two-mass oscillator (validation model B), same topologies as Ly1..Ly6
    _ly("L1", parallel(K("ky"), C("cs")), "ky/s + cs", ("cs",), {**_B, "cs": 5.20e4}),
    _ly(
        "L2",
        parallel(K("ky"), C("cs"), B("bs")),
        "ky/s + cs + bs s",
        ("cs", "bs"),
        {**_B, "cs": 5.20e4, "bs": 6.67e3},
    ),
    _ly(
        "L3",
        parallel(K("ky"), series(K("ks"), C("cs"))),
        "ky/s + (s/ks + 1/cs)^-1",
        ("ks", "cs"),
        {**_B, "ks": 2.99e5, "cs": 5.20e4},
    ),
    _ly(
        "L4",
        parallel(K("ky"), series(K("ks"), C("cs")), B("bs")),
        "ky/s + (s/ks + 1/cs)^-1 + bs s",
        ("ks", "cs", "bs"),
        {**_B, "ks": 2.99e5, "cs": 5.20e4, "bs": 6.67e3},
    ),
    _ly(
        "L5",
        parallel(K("ky"), series(K("ks"), C("cs"), B("bs"))),
        "ky/s + (s/ks + 1/cs + 1/(bs s))^-1",
        ("ks", "cs", "bs"),
        {**_B, "ks": 2.99e5, "cs": 5.20e4, "bs": 6.67e3},
    ),
    _ly(
        "L6",
        parallel(K("ky"), series(K("ks"), C("cs"), B("bs")), B("bs2")),
        "ky/s + (s/ks + 1/cs + 1/(bs s))^-1 + bs2 s",
        ("ks", "cs", "bs", "bs2"),
        {**_B, "ks": 2.99e5, "cs": 5.20e4, "bs": 6.67e3, "bs2": 4.0e3},
    ),
    # four-axle trailing-arm bush, lateral (S1, S3) and longitudinal (SX1)
    _ly(
        "S1",
        parallel(K("kby"), series(C("cby"), K("k1y"))),
        "kby/s + (1/cby + s/k1y)^-1",
        ("k1y", "cby"),
        {"kby": 1.752e6, "cby": 1.75e3, "k1y": 3.75e6},
    ),
    _ly(
        "SX1",
        parallel(K("kbx"), series(C("cbx"), K("kcx"))),
        "kbx/s + (1/cbx + s/kcx)^-1",
        ("kbx", "cbx", "kcx"),
        {"kbx": 7.0e6, "cbx": 7.0e3, "kcx": 14.0e6},
    ),
    _ly(
        "S3",
        parallel(K("kby"), series(K("k1y"), parallel(C("cby"), B("bby")))),
        "kby/s + (s/k1y + 1/(cby + bby s))^-1",
        ("k1y", "cby", "bby"),
        {"kby": 1.752e6},
    ),
    # single elements and simple pairs, for the fixed elements of a vehicle (any site
    # may hold any layout; these are the defaults of the plain springs and dampers)
    _ly("spring", K("k"), "k/s", ("k",), {}),
    _ly("damper", C("c"), "c", ("c",), {}),
    _ly("spring-damper", parallel(K("k"), C("c")), "k/s + c", ("k", "c"), {}),
    _ly("maxwell", series(K("k"), C("c")), "(s/k + 1/c)^-1", ("k", "c"), {}),
    _ly(
        "GN1",
        parallel(
            K("ky"),
            series(K("k1"), parallel(K("k2"), series(K("k3"), B("b")), series(K("k4"), C("c")))),
        ),
        "ky/s + GN1(k1..k4, c, b)",
        ("k1", "k2", "k3", "k4", "c", "b"),
        {},
    ),
    _ly(
        "GN2",
        parallel(
            K("ky"),
            K("k2"),
            series(K("k1"), parallel(B("b"), K("k3")), parallel(C("c"), K("k4"))),
        ),
        "ky/s + GN2(k1..k4, c, b)",
        ("k1", "k2", "k3", "k4", "c", "b"),
        {},
    ),
]

LAYOUTS: dict[str, LayoutSpec] = {s.name: s for s in _SPECS}


def layout_names() -> list[str]:
    """Names of the built-in layouts."""
    return list(LAYOUTS)


def layout(name: str, **values: float) -> Network:
    """Build the named layout with ``values`` overriding its defaults.

    Raises
    ------
    NetworkError
        For an unknown layout name, a missing or unknown parameter, or a bad value.
    """
    try:
        spec = LAYOUTS[name]
    except KeyError:
        raise NetworkError(
            f"unknown network layout {name!r}; known layouts: {', '.join(LAYOUTS)}"
        ) from None
    return spec.network(**values)


_ONE = {"k": 1.0, "c": 1.0, "b": 1.0}
_SP8 = {
    "k∥c∥b": parallel(K("k"), C("c"), B("b")),
    "k—c—b": series(K("k"), C("c"), B("b")),
    "k∥(c—b)": parallel(K("k"), series(C("c"), B("b"))),
    "c∥(k—b)": parallel(C("c"), series(K("k"), B("b"))),
    "b∥(k—c)": parallel(B("b"), series(K("k"), C("c"))),
    "k—(c∥b)": series(K("k"), parallel(C("c"), B("b"))),
    "c—(k∥b)": series(C("c"), parallel(K("k"), B("b"))),
    "b—(k∥c)": series(B("b"), parallel(K("k"), C("c"))),
}
_SP8_SIG = {Network(t, _ONE).signature(): n for n, t in _SP8.items()}


def collapsed_layout(net: Network, static: str | None = None) -> str:
    """Name the 1k1c1b layout a (generic) network reduced to.

    ``static`` names the fixed parallel static spring to set aside first (``"ky"`` for
    GN1/GN2). Returns e.g. ``"k—(c∥b)"``, or the simplified description if the
    network is not one of the eight.
    """
    if static is not None:
        if static not in net.values:
            raise NetworkError(f"network has no static spring {static!r}")
        net = net.with_values(**{static: 0.0})
    return _SP8_SIG.get(net.signature(), net.describe())
