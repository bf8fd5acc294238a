"""Suspension networks of springs, dampers and inerters, defined once.

A network is a series–parallel tree of three ideal one-port elements, each naming the
parameter that holds its value:

=========  ==========  ==================  ================
element    unit        force               admittance Y(s)
=========  ==========  ==================  ================
spring k   N/m         k x                 k / s
damper c   N s/m       c v                 c
inerter b  kg          b a                 b s
=========  ==========  ==================  ================

(x, v, a: relative displacement, velocity and acceleration across the element.)
Parallel admittances add; series admittances add as reciprocals (force–current
analogy). From the one tree come

* :meth:`Network.admittance`, vectorised over complex ``s``;
* :meth:`Network.state_space`, a realisation of the displacement impedance
  ``F = s Y(s) x`` for linear analysis;
* :meth:`Network.port_model`, the element list in *port coordinates* that
  :mod:`railmj.networks.realise` turns into MuJoCo tendons, flywheels and node joints.

Springs may be ``0`` (an open branch) or ``numpy.inf`` (rigid); dampers and inerters may
be ``0`` (open). A network is first *simplified* (open and rigid branches removed,
like elements in the same series or parallel group merged) so that a generic network
whose springs go to the limits collapses onto the specific layout it represents —
:meth:`Network.describe` names that layout.

Port coordinates
----------------
A series group of ``n`` children has ``n - 1`` internal node coordinates ``z_i``: child
``i < n`` stretches by ``z_i`` and the last child by ``x - sum(z)``. Every element's
extension is therefore a fixed linear combination ``w . [x, z]`` of the port
extension and the node coordinates, which is exactly what a MuJoCo fixed tendon is.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import numpy.polynomial.polynomial as P

from railmj.core.errors import NetworkError

__all__ = [
    "ELEMENT_UNITS",
    "Element",
    "Network",
    "NetworkStateSpace",
    "Parallel",
    "PortElement",
    "PortModel",
    "Series",
    "damper",
    "inerter",
    "parallel",
    "series",
    "spring",
]

ELEMENT_UNITS = {"spring": "N/m", "damper": "N s/m", "inerter": "kg"}
_SYMBOL = {"spring": "k", "damper": "c", "inerter": "b"}


# --------------------------------------------------------------------------- topology


@dataclass(frozen=True)
class Element:
    """One ideal element; ``param`` names the parameter holding its value."""

    kind: str
    param: str

    def __post_init__(self) -> None:
        if self.kind not in ELEMENT_UNITS:
            raise NetworkError(
                f"unknown element kind {self.kind!r} for parameter {self.param!r}; "
                f"expected one of {sorted(ELEMENT_UNITS)}"
            )
        if not isinstance(self.param, str) or not self.param:
            raise NetworkError(
                f"element parameter name must be a non-empty string, got {self.param!r}"
            )

    @property
    def unit(self) -> str:
        return ELEMENT_UNITS[self.kind]

    def params(self) -> list[str]:
        return [self.param]


@dataclass(frozen=True)
class Series:
    """Children connected end to end (same force, extensions add)."""

    children: tuple

    def params(self) -> list[str]:
        return [p for c in self.children for p in c.params()]


@dataclass(frozen=True)
class Parallel:
    """Children connected side by side (same extension, forces add)."""

    children: tuple

    def params(self) -> list[str]:
        return [p for c in self.children for p in c.params()]


def spring(param: str) -> Element:
    """A spring whose stiffness [N/m] is the parameter ``param``."""
    return Element("spring", param)


def damper(param: str) -> Element:
    """A damper whose damping [N s/m] is the parameter ``param``."""
    return Element("damper", param)


def inerter(param: str) -> Element:
    """An inerter whose inertance [kg] is the parameter ``param``."""
    return Element("inerter", param)


def _check_children(kind: str, children: tuple) -> tuple:
    if len(children) < 1:
        raise NetworkError(f"a {kind} group needs at least one child, got none")
    for c in children:
        if not isinstance(c, Element | Series | Parallel):
            raise NetworkError(
                f"a {kind} group takes elements or groups, got {c!r} ({type(c).__name__})"
            )
    return tuple(children)


def series(*children) -> Series:
    """Connect ``children`` in series."""
    return Series(_check_children("series", children))


def parallel(*children) -> Parallel:
    """Connect ``children`` in parallel."""
    return Parallel(_check_children("parallel", children))


# ----------------------------------------------------------------- simplified network

# Sentinels of the simplification: an open branch carries no force, a rigid one no
# extension.
OPEN = "open"
RIGID = "rigid"


@dataclass(frozen=True)
class _Prim:
    """A merged primitive: ``kind`` with value ``sum(coef * value(param))`` combined
    in parallel (``mode='sum'``) or series (``mode='recip'``)."""

    kind: str
    params: tuple[str, ...]
    mode: str  # "sum" (parallel merge) or "recip" (series merge)

    def value(self, values: Mapping[str, float]) -> float:
        v = [values[p] for p in self.params]
        if self.mode == "sum" or len(v) == 1:
            return float(sum(v))
        return float(1.0 / sum(1.0 / x for x in v))

    def label(self) -> str:
        sym = _SYMBOL[self.kind]
        if len(self.params) == 1:
            return f"{sym}[{self.params[0]}]"
        op = "+" if self.mode == "sum" else "⊕"
        return f"{sym}[{op.join(self.params)}]"


def _simplify(node, values: Mapping[str, float]):
    """Return an equivalent tree of ``_Prim`` / ('S'|'P', children) or OPEN/RIGID."""
    if isinstance(node, Element):
        v = values[node.param]
        if v == 0.0:
            return OPEN
        if math.isinf(v):
            return RIGID
        return _Prim(node.kind, (node.param,), "sum")
    is_series = isinstance(node, Series)
    kids = [_simplify(c, values) for c in node.children]
    absorbing, neutral = (OPEN, RIGID) if is_series else (RIGID, OPEN)
    if absorbing in kids:
        return absorbing
    kids = [k for k in kids if k != neutral]
    if not kids:
        return neutral
    tag = "S" if is_series else "P"
    flat: list = []
    for k in kids:  # flatten nested groups of the same kind
        if isinstance(k, tuple) and k[0] == tag:
            flat.extend(k[1])
        else:
            flat.append(k)
    merged: dict[str, list[str]] = {}
    others = []
    mode = "recip" if is_series else "sum"
    for k in flat:
        # a merged primitive joins this group's merge only if it merged the same way
        # (springs in series inside a parallel group stay one series spring)
        if isinstance(k, _Prim) and (len(k.params) == 1 or k.mode == mode):
            merged.setdefault(k.kind, []).extend(k.params)
        else:
            others.append(k)
    prims = [_Prim(kind, tuple(ps), mode) for kind, ps in merged.items()]
    out = prims + others
    if len(out) == 1:
        return out[0]
    return (tag, tuple(out))


def _describe(node) -> str:
    if node in (OPEN, RIGID):
        return node
    if isinstance(node, _Prim):
        return node.label()
    tag, kids = node
    sep = " ∥ " if tag == "P" else " — "
    parts = []
    for k in kids:
        d = _describe(k)
        parts.append(f"({d})" if isinstance(k, tuple) else d)
    return sep.join(parts)


def _signature(node):
    """A value-free canonical form used to name collapsed layouts."""
    if node in (OPEN, RIGID):
        return node
    if isinstance(node, _Prim):
        return _SYMBOL[node.kind]
    tag, kids = node
    return (tag, tuple(sorted((_signature(k) for k in kids), key=repr)))


# ------------------------------------------------------------------ port model


@dataclass(frozen=True)
class PortElement:
    """One merged element acting on the extension ``w . [x, z_1 .. z_m]``.

    ``kind`` is ``spring``, ``damper``, ``inerter`` or ``maxwell``: a spring and a
    damper of the same series group in series with each other, realised without an
    internal node (see :mod:`railmj.networks.realise`); then ``prim`` is the spring and
    ``prim2`` the damper.
    """

    kind: str
    prim: _Prim
    w: np.ndarray  # (1 + nnode,)
    prim2: _Prim | None = None

    def value(self, values: Mapping[str, float]) -> float:
        return self.prim.value(values)

    def damper_value(self, values: Mapping[str, float]) -> float:
        return self.prim2.value(values)

    def impedance(self, s, values: Mapping[str, float]):
        """Displacement impedance ``F / x`` [N/m] at complex ``s``."""
        v = self.value(values)
        if self.kind == "spring":
            return v + 0 * s
        if self.kind == "damper":
            return v * s
        if self.kind == "inerter":
            return v * s * s
        c = self.damper_value(values)
        return 1.0 / (1.0 / v + 1.0 / (c * s))

    def label(self) -> str:
        if self.kind == "maxwell":
            return f"({self.prim.label()} — {self.prim2.label()})"
        return self.prim.label()


@dataclass(frozen=True)
class PortModel:
    """Elements in port coordinates: extension of element e is ``w_e . [x, z]``."""

    nnode: int
    elements: tuple[PortElement, ...]

    def flywheel_nodes(self) -> dict[int, int]:
        """``{node index: element index}`` of inerters whose extension is one node
        coordinate: that node can be realised by the flywheel hinge itself."""
        out: dict[int, int] = {}
        for k, e in enumerate(self.elements):
            if e.kind != "inerter" or e.w[0] != 0.0:
                continue
            nz = np.flatnonzero(e.w[1:])
            if len(nz) == 1 and e.w[1 + nz[0]] == 1.0 and nz[0] not in out:
                out[int(nz[0])] = k
        return out

    def matrices(self, values: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Inertance, damping and stiffness matrices over ``[x, z]`` (kg, N s/m, N/m).

        A Maxwell element counts with its spring in the stiffness and its damper in the
        damping matrix (for structural checks; it is not exact dynamics).
        """
        n = 1 + self.nnode
        mats = {k: np.zeros((n, n)) for k in ELEMENT_UNITS}
        for e in self.elements:
            ww = np.outer(e.w, e.w)
            if e.kind == "maxwell":
                mats["spring"] += e.value(values) * ww
                mats["damper"] += e.damper_value(values) * ww
            else:
                mats[e.kind] += e.value(values) * ww
        return mats["inerter"], mats["damper"], mats["spring"]

    def impedance_matrix(self, s: complex, values: Mapping[str, float]) -> np.ndarray:
        """``sum_e Z_e(s) w_e w_e^T`` over ``[x, z]`` [N/m]."""
        n = 1 + self.nnode
        Z = np.zeros((n, n), dtype=complex)
        for e in self.elements:
            Z += e.impedance(s, values) * np.outer(e.w, e.w)
        return Z

    def port_impedance(self, s: complex, values: Mapping[str, float]) -> complex:
        """Impedance at the port with the internal nodes eliminated [N/m]."""
        Z = self.impedance_matrix(s, values)
        if self.nnode == 0:
            return complex(Z[0, 0])
        return complex(Z[0, 0] - Z[0, 1:] @ np.linalg.solve(Z[1:, 1:], Z[1:, 0]))


def _maxwell_pair(kids) -> tuple[list, tuple | None]:
    """Split a series group's children into the rest and a (spring, damper) pair."""
    springs = [k for k in kids if isinstance(k, _Prim) and k.kind == "spring"]
    dampers = [k for k in kids if isinstance(k, _Prim) and k.kind == "damper"]
    if springs and dampers:
        pair = (springs[0], dampers[0])
        return [k for k in kids if k is not pair[0] and k is not pair[1]], pair
    return list(kids), None


def _port_elements(node, w: np.ndarray, counter: list[int], out: list, nmax: int) -> None:
    if isinstance(node, _Prim):
        out.append(PortElement(node.kind, node, w))
        return
    tag, kids = node
    if tag == "P":
        for k in kids:
            _port_elements(k, w, counter, out, nmax)
        return
    rest_kids, pair = _maxwell_pair(kids)
    # Children that carry an inerter go first: their extension is then a bare node
    # coordinate, which the realisation can make the flywheel's own hinge (exact, no
    # light node and no soft constraint on it). A spring-damper pair goes last.
    items = sorted(rest_kids, key=lambda k: 0 if _has_inerter(k) else 1)
    if pair is not None:
        items.append(pair)
    rest = w.copy()
    for k in items[:-1]:
        wi = np.zeros(nmax)
        wi[1 + counter[0]] = 1.0
        counter[0] += 1
        rest = rest - wi
        _emit(k, wi, counter, out, nmax)
    _emit(items[-1], rest, counter, out, nmax)


def _emit(item, w, counter, out, nmax) -> None:
    if (
        isinstance(item, tuple)
        and len(item) == 2
        and isinstance(item[0], _Prim)
        and isinstance(item[1], _Prim)
    ):
        out.append(PortElement("maxwell", item[0], w, item[1]))
    else:
        _port_elements(item, w, counter, out, nmax)


def _has_inerter(node) -> bool:
    if isinstance(node, _Prim):
        return node.kind == "inerter"
    tag, kids = node
    return tag == "P" and any(isinstance(k, _Prim) and k.kind == "inerter" for k in kids)


def _count_nodes(node) -> int:
    if isinstance(node, _Prim):
        return 0
    tag, kids = node
    if tag == "S":
        rest, pair = _maxwell_pair(kids)
        own = len(rest) + (1 if pair else 0) - 1
        return own + sum(_count_nodes(k) for k in rest)
    return sum(_count_nodes(k) for k in kids)


# ----------------------------------------------------------------- state space


@dataclass(frozen=True)
class NetworkStateSpace:
    """``F = d0 x + d1 x' + d2 x'' + C xi``, ``xi' = A xi + B x`` (x: port extension [m]).

    ``d0`` [N/m], ``d1`` [N s/m], ``d2`` [kg]; ``A`` (n, n) [1/s], ``B`` (n,), ``C`` (n,).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    d0: float
    d1: float
    d2: float

    @property
    def nstate(self) -> int:
        return self.A.shape[0]

    def impedance(self, s: np.ndarray) -> np.ndarray:
        """Displacement impedance ``F/x = s Y(s)`` evaluated from the realisation."""
        s = np.asarray(s, dtype=complex)
        out = self.d0 + self.d1 * s + self.d2 * s**2
        if self.nstate:
            eye = np.eye(self.nstate)
            flat = s.ravel()
            extra = np.array([self.C @ np.linalg.solve(si * eye - self.A, self.B) for si in flat])
            out = out + extra.reshape(s.shape)
        return out


def _poly_tf(node, values: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """Admittance as ascending polynomials (num, den)."""
    if isinstance(node, _Prim):
        v = node.value(values)
        if node.kind == "spring":
            return np.array([v]), np.array([0.0, 1.0])
        if node.kind == "damper":
            return np.array([v]), np.array([1.0])
        return np.array([0.0, v]), np.array([1.0])
    tag, kids = node
    tfs = [_poly_tf(k, values) for k in kids]
    if tag == "P":
        num, den = tfs[0]
        for n2, d2 in tfs[1:]:
            num, den = P.polyadd(P.polymul(num, d2), P.polymul(n2, den)), P.polymul(den, d2)
    else:  # 1/Y = sum(D_i/N_i)
        num, den = tfs[0][1], tfs[0][0]  # reciprocal of first
        for n2, d2 in tfs[1:]:
            num, den = P.polyadd(P.polymul(num, n2), P.polymul(d2, den)), P.polymul(den, n2)
        num, den = den, num
    return _strip_common_s(num, den)


def _strip_common_s(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    scale = max(np.max(np.abs(num)), np.max(np.abs(den)), 1e-300)
    tol = 1e-13 * scale
    while len(num) > 1 and len(den) > 1 and abs(num[0]) <= tol and abs(den[0]) <= tol:
        num, den = num[1:], den[1:]
    return P.polytrim(num, 0.0), P.polytrim(den, 0.0)


# -------------------------------------------------------------------------- network


@dataclass(frozen=True)
class Network:
    """A suspension network: a topology plus the values of its parameters.

    Parameters
    ----------
    topology : Element | Series | Parallel
        The series–parallel tree.
    values : Mapping[str, float]
        Value of every parameter the tree names, in the unit of its element kind
        (spring N/m, damper N s/m, inerter kg).
    name : str, optional
        Layout name, e.g. ``"Ly4"``.

    Examples
    --------
    >>> net = Network(parallel(spring("Ky"), damper("c")), {"Ky": 2.555e5, "c": 1.51e4})
    >>> complex(net.admittance(2j * 3.14159)).real
    15100.0
    """

    topology: Element | Series | Parallel
    values: Mapping[str, float]
    name: str | None = None
    _kinds: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        kinds: dict[str, str] = {}
        self._collect_kinds(self.topology, kinds)
        object.__setattr__(self, "_kinds", kinds)
        vals = dict(self.values)
        missing = [p for p in kinds if p not in vals]
        if missing:
            raise NetworkError(
                f"network {self.name or ''} is missing values for {missing} "
                f"(units: {', '.join(f'{p} [{ELEMENT_UNITS[kinds[p]]}]' for p in missing)})"
            )
        extra = [p for p in vals if p not in kinds]
        if extra:
            raise NetworkError(
                f"network {self.name or ''} has no element named {extra}; "
                f"its parameters are {sorted(kinds)}"
            )
        clean = {p: _check_value(p, kinds[p], vals[p]) for p in kinds}
        object.__setattr__(self, "values", clean)

    @staticmethod
    def _collect_kinds(node, kinds: dict[str, str]) -> None:
        if isinstance(node, Element):
            prev = kinds.setdefault(node.param, node.kind)
            if prev != node.kind:
                raise NetworkError(
                    f"parameter {node.param!r} names both a {prev} and a {node.kind}"
                )
            return
        if not isinstance(node, Series | Parallel):
            raise NetworkError(f"not a network element or group: {node!r}")
        for c in node.children:
            Network._collect_kinds(c, kinds)

    # -- introspection -------------------------------------------------------------

    @property
    def params(self) -> list[str]:
        """Parameter names in tree order."""
        return list(self._kinds)

    def kind_of(self, param: str) -> str:
        """Element kind (spring, damper, inerter) of ``param``."""
        return self._kinds[param]

    def with_values(self, **values: float) -> Network:
        """A copy with some parameter values replaced."""
        unknown = [p for p in values if p not in self._kinds]
        if unknown:
            raise NetworkError(
                f"network {self.name or ''} has no parameter {unknown}; "
                f"its parameters are {self.params}"
            )
        return Network(self.topology, {**self.values, **values}, self.name)

    def simplified(self):
        """The tree with open/rigid branches removed and like elements merged."""
        return _simplify(self.topology, self.values)

    def describe(self) -> str:
        """Human-readable form of the simplified network, e.g. ``k[Ky] ∥ c[c]``."""
        return _describe(self.simplified())

    def signature(self):
        """Value-free canonical form of the simplified topology (for comparing layouts)."""
        return _signature(self.simplified())

    # -- analytic forms ------------------------------------------------------------

    def admittance(self, s) -> np.ndarray:
        """Admittance ``Y(s) = F / v`` [N s/m] at complex frequencies ``s`` [1/s]."""
        s = np.asarray(s, dtype=complex)
        return _admittance(self.simplified(), self.values, s)

    def transfer_polynomials(self) -> tuple[np.ndarray, np.ndarray]:
        """``Y(s) = num(s) / den(s)`` as ascending coefficient arrays."""
        simp = self.simplified()
        if simp in (OPEN, RIGID):
            raise NetworkError(f"network {self.name or ''} is {simp}: no finite admittance")
        return _poly_tf(simp, self.values)

    def state_space(self) -> NetworkStateSpace:
        """Realise the displacement impedance ``F = s Y(s) x`` (see NetworkStateSpace)."""
        num, den = self.transfer_polynomials()
        znum = P.polymulx(num)  # s * Y(s)
        q, r = P.polydiv(znum, den)
        q = np.concatenate([q, np.zeros(3)])
        if len(P.polytrim(q, 1e-300)) > 3:
            raise NetworkError(f"impedance of {self.describe()} is not realisable")
        d0, d1, d2 = (float(x) for x in q[:3])
        r = P.polytrim(r, 0.0)
        n = len(den) - 1
        if n == 0 or not np.any(r):
            return NetworkStateSpace(np.zeros((0, 0)), np.zeros(0), np.zeros(0), d0, d1, d2)
        lead = den[-1]
        a = den[:-1] / lead  # monic, ascending
        rr = np.zeros(n)
        rr[: len(r)] = r / lead
        # controllable canonical form
        A = np.zeros((n, n))
        A[:-1, 1:] = np.eye(n - 1)
        A[-1, :] = -a
        B = np.zeros(n)
        B[-1] = 1.0
        return NetworkStateSpace(A, B, rr.copy(), d0, d1, d2)

    def port_model(self) -> PortModel:
        """Elements in port coordinates, checked for well-posed internal nodes."""
        simp = self.simplified()
        if simp == RIGID:
            raise NetworkError(
                f"network {self.name or ''} is rigid (a spring at inf with no series "
                "compliance): it cannot be realised as a force element"
            )
        if simp == OPEN:
            return PortModel(0, ())
        nnode = _count_nodes(simp)
        out: list[PortElement] = []
        w = np.zeros(1 + nnode)
        w[0] = 1.0
        _port_elements(simp, w, [0], out, 1 + nnode)
        pm = PortModel(nnode, tuple(out))
        self._check_nodes(pm)
        return pm

    def _check_nodes(self, pm: PortModel) -> None:
        """Every internal node direction without inertia needs stiffness.

        A node with neither inertia nor stiffness (only dampers reach it) has no rest
        position: it drifts, and its light realisation mass makes a mode with no
        restoring force. Such a chain is rejected. A node with stiffness but no inertia
        is fine (it gets a light mass, see :func:`railmj.networks.realise.add_network`).
        """
        if pm.nnode == 0:
            return
        Bm, _, Km = (m[1:, 1:] for m in pm.matrices(_unit_values(self)))
        evals, evecs = np.linalg.eigh(Bm)
        null = evecs[:, evals < 1e-9 * max(1.0, evals.max(initial=0.0))]
        if null.shape[1] == 0:
            return
        kv, kvec = np.linalg.eigh(null.T @ Km @ null)
        if kv.min() > 1e-12:
            return
        direction = null @ kvec[:, 0]
        bad = [e.label() for e in pm.elements if abs(e.w[1:] @ direction) > 1e-9]
        raise NetworkError(
            f"network {self.name or ''} ({self.describe()}) has an internal node with no "
            f"inertia and no stiffness: the node joining {bad} has no rest position "
            "(add a spring to it, or an inerter; dampers alone in series merge into one)"
        )


def _unit_values(net: Network) -> dict[str, float]:
    """Values with every finite element replaced by 1 (for structural checks)."""
    return {p: (1.0 if 0 < v < math.inf else v) for p, v in net.values.items()}


def _admittance(node, values, s: np.ndarray) -> np.ndarray:
    if node == OPEN:
        return np.zeros_like(s)
    if node == RIGID:
        return np.full_like(s, np.inf)
    if isinstance(node, _Prim):
        v = node.value(values)
        if node.kind == "spring":
            return v / s
        if node.kind == "damper":
            return np.full_like(s, v)
        return v * s
    tag, kids = node
    ys = [_admittance(k, values, s) for k in kids]
    if tag == "P":
        return sum(ys)
    return 1.0 / sum(1.0 / y for y in ys)


def _check_value(param: str, kind: str, value) -> float:
    unit = ELEMENT_UNITS[kind]
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise NetworkError(f"{kind} {param} must be a number [{unit}], got {value!r}") from None
    if math.isnan(v):
        raise NetworkError(f"{kind} {param} must be a number [{unit}], got NaN")
    if v < 0:
        raise NetworkError(f"{kind} {param} must be >= 0 [{unit}], got {v:g} {unit}")
    if math.isinf(v) and kind != "spring":
        raise NetworkError(
            f"{kind} {param} must be finite [{unit}], got inf (only springs may be rigid)"
        )
    return v
