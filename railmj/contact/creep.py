"""Creep laws: linear (Kalker), Johnson–Vermeulen saturation and Polach.

Sign convention (the one used throughout railmj): every law returns the creep forces
and spin moment that the **rail exerts on the wheel**, opposing the creepage (Kalker)::

    Fx = -f11 xi_x,   Fy = -f22 xi_y - f23 phi,   Mz = f23 xi_y - f33 phi

in the linear range; the saturating laws keep that sign and direction. The creepages
``xi_x``, ``xi_y`` and the spin ``phi`` [rad/m] are Kalker's (see
:mod:`railmj.contact.linear_wheelset` for those of a wheelset with linear conicity).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from railmj.contact.coefficients import (
    kalker_coefficients,
    seed_creep_coefficients,
)
from railmj.core.constants import E_STEEL, G_STEEL, NU_STEEL
from railmj.core.errors import ConfigError, ParameterError
from railmj.core.schema import (
    check_in_range,
    check_mu,
    check_nu,
    check_positive,
    check_positive_array,
)

# Below this normal load [N] a wheel is treated as unloaded (lifted): saturating laws
# then return ~0 instead of dividing by zero.
TINY_LOAD = 1e-12
# Guards divisions by a creepage magnitude that may be exactly zero.
TINY = 1e-300

__all__ = [
    "CREEP_LAWS",
    "POLACH_2005_PRESETS",
    "CreepLaw",
    "JohnsonVermeulen",
    "LinearCreep",
    "Polach",
    "linear_creep_forces",
    "make_creep_law",
]

# Johnson-Vermeulen: the cubic reaches mu N at u = 3 with zero slope.
_JV_U_SAT = 3.0


class CreepLaw:
    """Common interface of the creep laws.

    Subclasses implement ``forces(xi_x, xi_y, phi, N) -> (Fx, Fy, Mz)`` on arrays of
    shape ``(nwheel,)`` (or scalars), with Kalker's sign (see the module docstring):
    the forces and moment the rail exerts on the wheel.
    """

    __slots__ = ()
    name = "creep-law"

    def forces(self, xi_x, xi_y, phi, N):
        """Creep forces and spin moment.

        Parameters
        ----------
        xi_x, xi_y : array_like, shape (nwheel,)
            Longitudinal and lateral creepages [-].
        phi : array_like, shape (nwheel,)
            Spin creepage [rad/m].
        N : array_like, shape (nwheel,)
            Normal load [N]; loads <= 0 (a lifted wheel) give no force in the
            saturating laws. The linear laws ignore it.

        Returns
        -------
        Fx, Fy : ndarray, shape (nwheel,)
            Longitudinal and lateral creep forces [N].
        Mz : ndarray, shape (nwheel,)
            Spin moment about the contact normal [N m].
        """
        raise NotImplementedError


def linear_creep_forces(xi_x, xi_y, phi, f11, f22, f23, f33=0.0):
    """Kalker's linear creep forces of the rail on the wheel: ``(Fx, Fy, Mz)`` [N, N,
    N m] from the creepages ``xi_x``, ``xi_y`` [-] and the spin ``phi`` [rad/m]::

        Fx = -f11 xi_x,   Fy = -f22 xi_y - f23 phi,   Mz = f23 xi_y - f33 phi

    The one definition of the linear law: plain arithmetic, so floats (the Python force
    path's callback) and arrays (:class:`LinearCreep`) alike; the C force path performs
    the same operations (checked bit for bit in the tests)."""
    return -f11 * xi_x, -f22 * xi_y - f23 * phi, f23 * xi_y - f33 * phi


class LinearCreep(CreepLaw):
    """Kalker's linear creep law, optionally scaled (``scale=0.5`` is "half creep").

    ``Fx = -s f11 xi_x``, ``Fy = -s (f22 xi_y + f23 phi)``, ``Mz = s (f23 xi_y - f33 phi)``
    with ``s = scale``: the rail's forces on the wheel (see the module docstring). No
    saturation: the forces grow without limit, which is the standard assumption of
    linear stability analysis.

    Parameters
    ----------
    f11, f22 : float or array_like, shape (nwheel,)
        Longitudinal and lateral creep coefficients [N].
    f23 : float or array_like
        Lateral/spin coefficient [N m].
    f33 : float or array_like
        Spin coefficient [N m²]; 0 drops the spin moment.
    scale : float
        Factor on every coefficient, in (0, 1] [-]; 0.5 allows for contaminated rails.

    Examples
    --------
    >>> law = LinearCreep(1e7, 1e7, 1e4)
    >>> law.forces(1e-3, 0.0, 0.0, 8e4)[0]
    -10000.0
    """

    __slots__ = ("f11", "f22", "f23", "f33", "scale", "_sf11", "_sf22", "_sf23", "_sf33")
    name = "linear"

    def __init__(self, f11, f22, f23, f33=0.0, scale: float = 1.0):
        self.f11 = check_positive_array("f11", f11, "N")
        self.f22 = check_positive_array("f22", f22, "N")
        self.f23 = check_positive_array("f23", f23, "N m", allow_zero=True)
        self.f33 = check_positive_array("f33", f33, "N m^2", allow_zero=True)
        self.scale = check_in_range("scale", scale, "-", 0.0, 1.0)
        self._sf11 = self.scale * self.f11
        self._sf22 = self.scale * self.f22
        self._sf23 = self.scale * self.f23
        self._sf33 = self.scale * self.f33

    @classmethod
    def from_seed(cls, N, r0, scale: float = 1.0, **kwargs) -> LinearCreep:
        """The seed two-axle coefficients (:func:`seed_creep_coefficients`), f33 = 0."""
        return cls(*seed_creep_coefficients(N, r0, **kwargs), 0.0, scale=scale)

    def forces(self, xi_x, xi_y, phi, N=None):
        return linear_creep_forces(xi_x, xi_y, phi, self._sf11, self._sf22, self._sf23, self._sf33)

    forces.__doc__ = CreepLaw.forces.__doc__

    def __repr__(self) -> str:
        return (
            f"LinearCreep(f11={self.f11!r}, f22={self.f22!r}, f23={self.f23!r}, "
            f"f33={self.f33!r}, scale={self.scale!r})"
        )


class JohnsonVermeulen(CreepLaw):
    """Johnson-Vermeulen / Shen-Hedrick-Elkins saturation of a linear law.

    With ``F0 = sqrt(Fx² + Fy²)`` of the linear forces (spin included in Fy) and
    ``u = F0 / (mu N)``, the resultant becomes ``F_R = mu N (u - u²/3 + u³/27)`` for
    ``u <= 3`` and ``mu N`` beyond, and Fx, Fy, Mz are all scaled by ``F_R / F0``.
    ``F_R`` rises monotonically (its slope is ``(1 - u/3)² >= 0``) and reaches
    ``mu N`` at u = 3 with zero slope, so it never exceeds ``mu N``; the direction of
    the linear force is kept.

    Parameters
    ----------
    linear : LinearCreep
        The linear law being saturated (full or half creep).
    mu : float
        Friction coefficient, in (0, 1.5] [-].
    """

    __slots__ = ("linear", "mu")
    name = "johnson-vermeulen"

    def __init__(self, linear: LinearCreep, mu: float):
        if not isinstance(linear, LinearCreep):
            raise ParameterError(
                f"linear must be a LinearCreep, got {type(linear).__name__} {linear!r}"
            )
        self.linear = linear
        self.mu = check_mu(mu)

    def forces(self, xi_x, xi_y, phi, N):
        fx, fy, mz = self.linear.forces(xi_x, xi_y, phi)
        f0 = np.sqrt(fx * fx + fy * fy)
        u = f0 / (self.mu * np.maximum(N, TINY_LOAD))
        # F_R / F0 without dividing by F0: the cubic over u for u <= 3, 1/u beyond,
        # written branch-free so that u = 0 gives 1 and a lifted wheel (u huge) ~0.
        uc = np.minimum(u, _JV_U_SAT)
        ratio = (1.0 - uc / 3.0 + uc * uc / 27.0) * (_JV_U_SAT / np.maximum(u, _JV_U_SAT))
        return fx * ratio, fy * ratio, mz * ratio

    forces.__doc__ = CreepLaw.forces.__doc__

    def __repr__(self) -> str:
        return f"JohnsonVermeulen({self.linear!r}, mu={self.mu!r})"


class Polach(CreepLaw):
    """Polach's creep force method, with the 2005 extension as an option.

    Formulas from the commonly quoted form ("reference") completed from Polach (1999), Vehicle
    System Dynamics 33 suppl., 728-739 ("paper": details the reference leaves out,
    taken from the paper as reproduced in public ports of its FORTRAN code), with
    ``Q = N`` the wheel load and a, b the semi-axes:

    * lateral creepage with spin (paper): ``xi_yc = xi_y + phi a`` if
      ``|xi_y + phi a| > |xi_y|``, else ``xi_y``; ``xi_c = sqrt(xi_x² + xi_yc²)``;
      ``xi = sqrt(xi_x² + xi_y²)``.
    * reference: ``c = sqrt((C11 xi_x/xi)² + (C22 xi_y/xi)²)``,
      ``eps = pi G a b c xi_c / (4 Q mu)``,
      ``F = (2 Q mu / pi) (k_A eps / (1 + (k_A eps)²) + arctan(k_S eps))``
      (``k_A = k_S = 1`` is the 1999 law); paper: ``Fx = F xi_x / xi_c``,
      ``Fy = F xi_y / xi_c + F_yS``.
    * spin, reference: ``K_S = 1 + 6.3 (1 - exp(-a/b))``,
      ``eps_M = 8 b sqrt(ab) G C23 |xi_yc| / (3 K_S Q mu)`` (the reference writes
      ``|phi_c|``; the paper uses the combined lateral creepage ``|xi_yc|``),
      ``delta = (eps_M² - 1) / (eps_M² + 1)`` and
      ``F_yS = (9/16) a Q mu K_S [eps_M (-delta³/3 + delta²/2 - 1/6)
      + (1/3)(1 - delta²)^1.5] phi / xi_c``. The factor ``Q phi / xi_c`` is from the
      paper; the reference's expression is this per unit ``Q phi / xi_c`` (on its own
      it has units of length).
    * falling friction (2005), reference: ``mu = mu0 ((1 - A) exp(-B w) + A)`` with the
      slip speed ``w = V xi_c``; off by default (``A = 1``).

    Limits (checked by the tests): for small creep ``F -> (k_A + k_S)/2 G a b c xi``,
    i.e. Kalker's ``f11 xi_x``, ``f22 xi_y`` and ``f23 phi`` for pure longitudinal,
    lateral and spin creepage when ``k_A = k_S = 1`` (with the sign of
    :class:`LinearCreep`); for large creep ``|F| -> mu Q``.
    Polach's method gives no spin moment: ``Mz`` is returned as zeros. The forces are
    the rail's on the wheel (opposing the creepage), like :class:`LinearCreep`.

    Parameters
    ----------
    a, b : float or array_like, shape (nwheel,)
        Contact semi-axes, longitudinal and lateral [m].
    mu : float
        Friction coefficient (``mu0`` with falling friction), in (0, 1.5] [-].
    C11, C22, C23 : float, optional
        Kalker coefficients in the G form [-]; default from :func:`kalker_coefficients`.
    G : float
        Shear modulus [Pa].
    k_A, k_S : float
        Reduction factors of the initial slope in the adhesion and slip areas (2005),
        in (0, 1] [-]; 1 gives the 1999 law.
    mu_ratio_inf : float
        ``A = mu_inf / mu0`` of the falling friction law, in (0, 1] [-]; 1 = constant.
    mu_decay : float
        ``B``, the exponential decrease of friction with slip speed [s/m].
    speed : float, optional
        Forward speed V used for the slip speed when ``forces`` is called without one
        [m/s]; needed only with falling friction.
    spin : bool
        Include the lateral force from spin (default True).
    """

    __slots__ = (
        "a",
        "b",
        "mu",
        "C11",
        "C22",
        "C23",
        "G",
        "k_A",
        "k_S",
        "mu_ratio_inf",
        "mu_decay",
        "speed",
        "spin",
        "_falling",
        "_eps_pre",
        "_epsm_pre",
        "_fys_pre",
    )
    name = "polach"

    def __init__(
        self,
        a,
        b,
        mu: float,
        *,
        C11: float | None = None,
        C22: float | None = None,
        C23: float | None = None,
        G: float = G_STEEL,
        k_A: float = 1.0,
        k_S: float = 1.0,
        mu_ratio_inf: float = 1.0,
        mu_decay: float = 0.0,
        speed: float | None = None,
        spin: bool = True,
    ):
        self.a = check_positive_array("a", a, "m")
        self.b = check_positive_array("b", b, "m")
        self.mu = check_mu(mu)
        table = kalker_coefficients(self.a / self.b)
        self.C11 = table[0] if C11 is None else check_positive_array("C11", C11, "-")
        self.C22 = table[1] if C22 is None else check_positive_array("C22", C22, "-")
        self.C23 = (
            table[2] if C23 is None else check_positive_array("C23", C23, "-", allow_zero=True)
        )
        self.G = check_positive("G", G, "Pa")
        self.k_A = check_in_range("k_A", k_A, "-", 0.0, 1.0)
        self.k_S = check_in_range("k_S", k_S, "-", 0.0, 1.0)
        self.mu_ratio_inf = check_in_range("mu_ratio_inf", mu_ratio_inf, "-", 0.0, 1.0)
        self.mu_decay = check_positive("mu_decay", mu_decay, "s/m", allow_zero=True)
        self.speed = None if speed is None else check_positive("speed", speed, "m/s")
        if not isinstance(spin, bool | np.bool_):
            raise ParameterError(f"spin must be true or false, got {spin!r}")
        self.spin = bool(spin)
        self._falling = self.mu_ratio_inf < 1.0 and self.mu_decay > 0.0
        self._eps_pre, self._epsm_pre, self._fys_pre = polach_constants(
            self.a, self.b, self.C23, self.G
        )

    def forces(self, xi_x, xi_y, phi, N, speed=None):
        """Creep forces; see :meth:`CreepLaw.forces`.

        ``speed`` [m/s] is the forward speed for the falling friction law (defaults to
        the constructor's ``speed``); it is ignored when friction is constant.
        """
        if self._falling:
            v = self.speed if speed is None else speed
            if v is None:
                raise ParameterError(
                    "speed must be given [m/s] when falling friction is on "
                    "(mu_ratio_inf < 1 and mu_decay > 0), got None"
                )
            falling = (self.mu_ratio_inf, self.mu_decay * v)
        else:
            falling = None
        return polach_forces(
            xi_x, xi_y, phi, N, self.a, self.C11, self.C22, self._eps_pre, self._epsm_pre,
            self._fys_pre, self.mu, self.k_A, self.k_S, self.spin, falling,
        )  # fmt: skip

    def __repr__(self) -> str:
        return (
            f"Polach(a={self.a!r}, b={self.b!r}, mu={self.mu!r}, k_A={self.k_A!r}, "
            f"k_S={self.k_S!r}, mu_ratio_inf={self.mu_ratio_inf!r}, "
            f"mu_decay={self.mu_decay!r}, spin={self.spin!r})"
        )


def polach_constants(a, b, C23, G):
    """``(eps_pre, epsm_pre, fys_pre)`` of :func:`polach_forces` for semi-axes ``a, b``
    [m], Kalker's ``C23`` [-] and the shear modulus ``G`` [Pa]."""
    k_s = 1.0 + 6.3 * (1.0 - np.exp(-a / b))
    return (
        np.pi * G * a * b / 4.0,
        8.0 * b * np.sqrt(a * b) * G * C23 / (3.0 * k_s),
        9.0 / 16.0 * a * k_s,
    )


def polach_forces(
    xi_x, xi_y, phi, N, a, C11, C22, eps_pre, epsm_pre, fys_pre, mu, k_A, k_S, spin, falling
):
    """Polach's creep forces (the formulas of :class:`Polach`), the one implementation
    used by the class and by the profile contact of a running vehicle.

    ``eps_pre, epsm_pre, fys_pre`` from :func:`polach_constants`; ``falling`` is None
    (constant friction) or ``(mu_ratio_inf, mu_decay * speed)``. Returns the rail's
    forces on the wheel ``(Fx, Fy, Mz = 0)``.
    """
    q = np.maximum(N, TINY_LOAD)
    if spin:
        xi_ys = xi_y + phi * a
        xi_yc = np.where(np.abs(xi_ys) > np.abs(xi_y), xi_ys, xi_y)
    else:
        xi_yc = xi_y
    xi_c = np.hypot(xi_x, xi_yc)
    xi = np.hypot(xi_x, xi_y)
    # c * xi, without dividing by a creepage that may be zero
    c_xi = np.hypot(C11 * xi_x, C22 * xi_y)
    if falling is not None:
        r, bv = falling
        mu_q = mu * ((1.0 - r) * np.exp(-bv * xi_c) + r) * q
    else:
        mu_q = mu * q
    inv_xi_c = 1.0 / np.maximum(xi_c, TINY)
    eps = eps_pre * c_xi * xi_c / (np.maximum(xi, TINY) * mu_q)
    ka_eps = k_A * eps
    f = mu_q * (ka_eps / (1.0 + ka_eps * ka_eps) + np.arctan(k_S * eps))
    f *= (2.0 / np.pi) * inv_xi_c
    fx = f * xi_x
    fy = f * xi_y
    if spin:
        eps_m = epsm_pre * np.abs(xi_yc) / mu_q
        # In terms of d = 1 - delta = 2 / (eps_M² + 1) the bracket has no
        # cancellation near delta = 1: -delta³/3 + delta²/2 - 1/6 = d² (d/3 - 1/2)
        # and 1 - delta² = d (2 - d).
        d = 2.0 / (eps_m * eps_m + 1.0)
        t = d * (2.0 - d)
        bracket = eps_m * d * d * (d / 3.0 - 0.5) + t * np.sqrt(t) / 3.0
        fy = fy + fys_pre * mu_q * bracket * phi * inv_xi_c
    return -fx, -fy, np.zeros_like(fx)


# Commonly quoted Polach (2005) parameter sets, unconfirmed:
# use them for sensitivity studies, not as validated data.
POLACH_2005_PRESETS: dict[str, dict[str, float]] = {
    "dry": {"k_A": 1.00, "k_S": 0.40, "mu": 0.55, "mu_ratio_inf": 0.40, "mu_decay": 0.60},
    "wet": {"k_A": 0.30, "k_S": 0.10, "mu": 0.30, "mu_ratio_inf": 0.40, "mu_decay": 0.20},
}

CREEP_LAWS = ("linear", "half", "johnson-vermeulen", "polach")
"""Names accepted by :func:`make_creep_law` under ``"law"``."""

# Contact descriptions accepted by make_creep_law: required keys, optional keys.
_CONTACT_KINDS = {
    "coefficients": ({"f11", "f22", "f23"}, {"f33", "a", "b", "G"}),
    "ellipse": ({"a", "b"}, {"G", "C11", "C22", "C23"}),
    "seed": ({"normal_load", "r0"}, {"E", "nu", "C11", "C22", "C23"}),
}
_CONTACT_KEYS = set().union(*(req | opt for req, opt in _CONTACT_KINDS.values()))
_LAW_KEYS = {
    "linear": {"law", "scale", "mu"},
    "half": {"law", "mu"},
    "johnson-vermeulen": {"law", "scale", "mu"},
    "polach": {
        "law",
        "mu",
        "preset",
        "k_A",
        "k_S",
        "mu_ratio_inf",
        "mu_decay",
        "speed",
        "spin",
    },
}
_CONTACT_HELP = (
    "f11, f22 [N], f23 [N m] (optionally f33 [N m^2], and a, b [m] for Polach); "
    "or a, b [m]; or normal_load [N] and r0 [m]"
)


def _contact_kind(cfg: Mapping) -> str:
    """Which contact description a config uses; ConfigError if none or mixed."""
    keys = set(cfg) & _CONTACT_KEYS
    if keys & {"f11", "f22", "f23", "f33"}:
        kind = "coefficients"
    elif keys & {"normal_load", "r0"}:
        kind = "seed"
    elif keys & {"a", "b"}:
        kind = "ellipse"
    else:
        raise ConfigError(
            f"creep law config must describe the contact by {_CONTACT_HELP}; got keys {sorted(cfg)}"
        )
    required, optional = _CONTACT_KINDS[kind]
    missing = required - keys
    stray = keys - required - optional
    if missing or stray:
        raise ConfigError(
            f"creep law contact given by {sorted(required)} (kind {kind!r}): "
            f"missing {sorted(missing)}, not allowed with it {sorted(stray)}; "
            f"describe the contact by {_CONTACT_HELP}"
        )
    if kind == "coefficients" and ("a" in keys) != ("b" in keys):
        raise ConfigError(f"give both a and b [m] or neither, got keys {sorted(cfg)}")
    return kind


def _contact_from_config(cfg: Mapping) -> dict:
    """Linear coefficients and (when known) the contact patch from a config mapping."""
    kind = _contact_kind(cfg)
    out: dict[str, Any] = {}
    if kind == "coefficients":
        out["f"] = (cfg["f11"], cfg["f22"], cfg["f23"], cfg.get("f33", 0.0))
        if "a" in cfg:
            out["patch"] = (cfg["a"], cfg["b"], cfg.get("G", G_STEEL))
    elif kind == "ellipse":
        a = check_positive_array("a", cfg["a"], "m")
        b = check_positive_array("b", cfg["b"], "m")
        G = check_positive("G", cfg.get("G", G_STEEL), "Pa")
        table = kalker_coefficients(a / b)
        C = [
            check_positive_array(k, cfg[k], "-") if k in cfg else t
            for k, t in zip(("C11", "C22", "C23"), table[:3], strict=True)
        ]
        ab = a * b
        out["f"] = (G * ab * C[0], G * ab * C[1], G * ab**1.5 * C[2], G * ab**2 * table[3])
        out["patch"] = (a, b, G)
    else:
        E = check_positive("E", cfg.get("E", E_STEEL), "Pa")
        nu = check_nu(cfg.get("nu", NU_STEEL))
        extra = {k: cfg[k] for k in ("C11", "C22", "C23") if k in cfg}
        f11, f22, f23 = seed_creep_coefficients(cfg["normal_load"], cfg["r0"], E, nu, **extra)
        out["f"] = (f11, f22, f23, 0.0)
        # The seed's patch is a circle with the same product ab.
        ab = (1.5 * (1.0 - nu**2) * float(cfg["normal_load"]) * float(cfg["r0"]) / E) ** (2.0 / 3.0)
        out["patch"] = (np.sqrt(ab), np.sqrt(ab), E / (2.0 * (1.0 + nu)))
    return out


def make_creep_law(config: Mapping) -> CreepLaw:
    """Build a creep law from a configuration mapping (e.g. a section of a job file).

    Keys:

    * ``law`` (required): one of :data:`CREEP_LAWS`; ``"half"`` is the linear law
      with ``scale = 0.5``.
    * ``mu`` [-]: friction coefficient in (0, 1.5]; required by
      ``"johnson-vermeulen"`` and ``"polach"`` (unless a Polach ``preset`` gives it),
      accepted and checked but unused by the linear laws.
    * ``scale`` [-]: factor on the linear coefficients (``"linear"``,
      ``"johnson-vermeulen"``), default 1.
    * the contact, by exactly one of

      - ``f11``, ``f22`` [N], ``f23`` [N m], optional ``f33`` [N m²]; Polach also needs
        the patch ``a``, ``b`` [m] (its C's are then ``f11 / (G ab)`` etc.);
      - ``a``, ``b`` [m], optional ``G`` [Pa] and ``C11``, ``C22``, ``C23``: the G form
        with Kalker's table;
      - ``normal_load`` [N], ``r0`` [m], optional ``E`` [Pa], ``nu``, ``C11``, ``C22``,
        ``C23``: the seed's E form (:func:`seed_creep_coefficients`); Polach then uses
        a circular patch of the same area with C's that reproduce the seed's f's.

    * Polach only: ``preset`` (``"dry"`` or ``"wet"``, :data:`POLACH_2005_PRESETS`,
      unconfirmed values), ``k_A``, ``k_S``, ``mu_ratio_inf``, ``mu_decay`` [s/m],
      ``speed`` [m/s], ``spin`` (bool); explicit keys override the preset.

    Raises
    ------
    ParameterError
        A value is out of range (unknown law name, ``mu`` outside (0, 1.5], ...).
    ConfigError
        The mapping has unknown or missing keys.

    Examples
    --------
    >>> law = make_creep_law({"law": "johnson-vermeulen", "mu": 0.6,
    ...                       "normal_load": 7.971e4, "r0": 0.45})
    >>> law.name, law.mu
    ('johnson-vermeulen', 0.6)
    """
    if not isinstance(config, Mapping):
        raise ConfigError(f"creep law config must be a mapping, got {type(config).__name__}")
    if "law" not in config:
        raise ConfigError(f"creep law config needs 'law', one of {list(CREEP_LAWS)}")
    raw = config["law"]
    law = raw.strip().lower() if isinstance(raw, str) else raw
    if law not in CREEP_LAWS:
        raise ParameterError(f"law must be one of {list(CREEP_LAWS)}, got {raw!r}")

    unknown = set(config) - _LAW_KEYS[law] - _CONTACT_KEYS
    if unknown:
        allowed = sorted(_LAW_KEYS[law] | _CONTACT_KEYS)
        raise ConfigError(
            f"unknown key(s) {sorted(unknown)} for creep law {law!r}; allowed: {allowed}"
        )

    contact = _contact_from_config(config)
    f11, f22, f23, f33 = contact["f"]

    if law in ("linear", "half"):
        if "mu" in config:
            check_mu(config["mu"])
        scale = 0.5 if law == "half" else config.get("scale", 1.0)
        return LinearCreep(f11, f22, f23, f33, scale=scale)

    if law == "johnson-vermeulen":
        if "mu" not in config:
            raise ConfigError("creep law 'johnson-vermeulen' needs 'mu' [-] in (0, 1.5]")
        linear = LinearCreep(f11, f22, f23, f33, scale=config.get("scale", 1.0))
        return JohnsonVermeulen(linear, config["mu"])

    # polach
    params: dict[str, Any] = {}
    if "preset" in config:
        preset = config["preset"]
        if preset not in POLACH_2005_PRESETS:
            raise ParameterError(
                f"preset must be one of {sorted(POLACH_2005_PRESETS)}, got {preset!r}"
            )
        params.update(POLACH_2005_PRESETS[preset])
    for key in ("mu", "k_A", "k_S", "mu_ratio_inf", "mu_decay", "speed", "spin"):
        if key in config:
            params[key] = config[key]
    if "mu" not in params:
        raise ConfigError("creep law 'polach' needs 'mu' [-] in (0, 1.5] (or a 'preset')")
    if "patch" not in contact:
        raise ConfigError(
            "creep law 'polach' needs the contact patch: give a, b [m] "
            "(or normal_load and r0) as well as or instead of f11, f22, f23"
        )
    a, b, G = contact["patch"]
    a = check_positive_array("a", a, "m")
    b = check_positive_array("b", b, "m")
    G = check_positive("G", G, "Pa")
    f11 = check_positive_array("f11", f11, "N")
    f22 = check_positive_array("f22", f22, "N")
    f23 = check_positive_array("f23", f23, "N m", allow_zero=True)
    ab = a * b
    return Polach(
        a,
        b,
        C11=f11 / (G * ab),
        C22=f22 / (G * ab),
        C23=f23 / (G * ab**1.5),
        G=G,
        **params,
    )
