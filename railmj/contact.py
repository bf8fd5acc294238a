"""Wheel-rail contact: creep coefficients, creep laws, flange contact, wear and damage.

Everything here is plain numpy and works element-wise on arrays of shape ``(nwheel,)``
(or on scalars). The creep laws' :meth:`~CreepLaw.forces` and the helpers
:func:`tgamma`, :func:`flange_force` are meant to be called inside the per-step
simulation callback, so they do no validation and build no objects: parameters are
checked once, when a law is constructed (directly or by :func:`make_creep_law`).

Sources are the project notes ``reference/wheel-rail.md`` (Kalker and Hertz tables,
Johnson-Vermeulen, Polach, damage and wear functions) and ``reference/vehicles.md``
section C (the seed two-axle model's creep coefficients and sign convention).

Sign convention
---------------
Two sign conventions for creep forces are in use in the sources:

* ``wheel-rail.md`` writes Kalker's linear law as the force that the **rail exerts on
  the wheel**, which opposes the creepage::

      Fx = -f11 xi_x,   Fy = -f22 xi_y - f23 phi,   Mz = f23 xi_y - f33 phi

* ``vehicles.md`` section C writes ``Fx = f11 xi_x``, ``Fy = f22 xi_y + f23 phi``: the
  same magnitudes with the opposite sign, i.e. the force that the **wheel exerts on
  the rail** (the creep force counted positive along the creepage). Its equations of
  motion confirm this: the lateral creep term on wheelset i,
  ``-(2 f22 / V) dy/dt + 2 f22 psi = -2 f22 xi_y``, is minus the sum of the two
  wheels' ``Fy`` (with ``phi = 0``).

This module uses the **section C form** everywhere: every ``forces`` method returns
``(Fx, Fy, Mz)`` with ``Fx = +f11 xi_x``, ``Fy = f22 xi_y + f23 phi``,
``Mz = -f23 xi_y + f33 phi`` in the linear range (the exact negative of the
``wheel-rail.md`` expressions), and the saturating laws keep that sign. The force and
moment applied **to the wheel** are therefore ``(-Fx, -Fy, -Mz)``. The spin ``phi`` has
Kalker's sign, the one that makes ``f23 phi`` add to ``f22 xi_y`` as above. Energy
(:func:`tgamma`) uses absolute values, so it is the same in both conventions.

Units are SI (N, m, Pa, rad/m for spin) except :func:`usfd_wear_rate`, whose model is
defined in N/mm² and µg/(m mm²).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from railmj.errors import ConfigError, ParameterError, check_finite, check_positive

__all__ = [
    "E_STEEL",
    "NU_STEEL",
    "G_STEEL",
    "MU_MAX",
    "CREEP_LAWS",
    "POLACH_2005_PRESETS",
    "seed_creep_coefficients",
    "hertz_coefficients",
    "hertz_ellipse",
    "kalker_coefficients",
    "kalker_creep_coefficients",
    "CreepLaw",
    "LinearCreep",
    "JohnsonVermeulen",
    "Polach",
    "make_creep_law",
    "tgamma",
    "rcf_damage",
    "usfd_wear_rate",
    "flange_force",
    "kinematic_wavelength",
    "contact_angle_parameter",
    "gravitational_stiffness",
]

# ---------------------------------------------------------------------------------------
# Defaults, in one place
# ---------------------------------------------------------------------------------------

E_STEEL = 2.0e11
"""Young's modulus of wheel and rail steel [Pa] (vehicles.md section C)."""

NU_STEEL = 0.3
"""Poisson's ratio of steel [-]; the Kalker table below is for this value."""

G_STEEL = E_STEEL / (2.0 * (1.0 + NU_STEEL))
"""Shear modulus ``E / (2 (1 + nu))`` ≈ 76.9 GPa [Pa]. (Polach quotes G ≈ 79 GPa; one
value is used for every law here so that their linear ranges agree.)"""

MU_MAX = 1.5
"""Largest friction coefficient accepted [-]; dry steel on steel is 0.3-0.6."""

# Below this normal load [N] a wheel is treated as unloaded (lifted): saturating laws
# then return ~0 instead of dividing by zero.
_TINY_LOAD = 1e-12
# Guards divisions by a creepage magnitude that may be exactly zero.
_TINY = 1e-300

# Kalker's coefficients for nu = 0.3 (wheel-rail.md). Columns a/b = 0.1 ... 1.0, then
# b/a = 0.9 ... 0.1. They are interpolated on s = a/b for a <= b and s = 2 - b/a for
# a > b, which puts the 19 columns at s = 0.1, 0.2, ..., 1.9, evenly spaced and
# continuous through a/b = 1.
_KALKER_S = np.round(np.arange(1, 20) * 0.1, 10)
# fmt: off
_KALKER_TABLE = np.array([
    # C11
    [3.618, 3.658, 3.712, 3.788, 3.862, 3.958, 4.042, 4.138, 4.232, 4.336,
     4.436, 4.572, 4.748, 4.984, 5.302, 5.77, 6.54, 7.988, 11.94],
    # C22
    [2.522, 2.636, 2.762, 2.900, 3.036, 3.174, 3.320, 3.458, 3.596, 3.732,
     3.88, 4.07, 4.302, 4.608, 5.032, 5.646, 6.622, 8.47, 13.44],
    # C23
    [0.5246, 0.6442, 0.7498, 0.8538, 0.9572, 1.06, 1.17, 1.28, 1.39, 1.502,
     1.626, 1.788, 1.996, 2.284, 2.688, 3.332, 4.458, 6.882, 15.28],
    # C33
    [8.964, 4.548, 3.112, 2.41, 1.988, 1.716, 1.52, 1.38, 1.27, 1.184,
     1.10, 1.023, 0.9424, 0.8638, 0.7852, 0.7074, 0.6284, 0.549, 0.4664],
])
# fmt: on

# Hertz coefficients m, n against theta, cos(theta) = |B - A| / (A + B) (wheel-rail.md).
_HERTZ_THETA_DEG = np.array([10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0])
_HERTZ_M = np.array([6.612, 3.778, 2.731, 2.130, 1.754, 1.486, 1.284, 1.128, 1.0])
_HERTZ_N = np.array([0.319, 0.408, 0.493, 0.567, 0.641, 0.717, 0.802, 0.893, 1.0])

# Johnson-Vermeulen: the cubic reaches mu N at u = 3 with zero slope.
_JV_U_SAT = 3.0


# ---------------------------------------------------------------------------------------
# Boundary checks (constructors and table look-ups only, never the hot path)
# ---------------------------------------------------------------------------------------


def _positive(name: str, value: Any, unit: str, *, allow_zero: bool = False):
    """``check_positive`` that also accepts arrays (checked element-wise)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number [{unit}], got {value!r}") from None
    if arr.ndim == 0:
        return check_positive(name, value, unit, allow_zero=allow_zero)
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite [{unit}], got {value!r}")
    bad = arr < 0 if allow_zero else arr <= 0
    if np.any(bad):
        bound = ">= 0" if allow_zero else "> 0"
        first = arr[bad].flat[0]
        raise ParameterError(
            f"{name} must be {bound} [{unit}] everywhere, got {first!r} {unit} in {value!r}"
        )
    return arr


def _finite(name: str, value: Any, unit: str):
    """``check_finite`` that also accepts arrays."""
    if np.ndim(value) == 0:
        return check_finite(name, value, unit)
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite [{unit}], got {value!r}")
    return arr


def _in_range(name: str, value: Any, unit: str, low: float, high: float, *, open_low=True):
    """Scalar ``value`` in ``(low, high]`` (or ``[low, high]``), else ParameterError."""
    v = check_finite(name, value, unit)
    lo_ok = v > low if open_low else v >= low
    if not (lo_ok and v <= high):
        bracket = "(" if open_low else "["
        raise ParameterError(
            f"{name} must be in {bracket}{low}, {high}] [{unit}], got {value!r} {unit}"
        )
    return v


def _check_mu(value: Any, name: str = "mu") -> float:
    return _in_range(name, value, "-", 0.0, MU_MAX)


def _check_nu(value: Any) -> float:
    v = check_finite("nu", value, "-")
    if not 0.0 <= v < 0.5:
        raise ParameterError(f"nu must be in [0, 0.5) [-], got {value!r}")
    return v


def _scalar_out(x: np.ndarray):
    """0-d arrays become numpy scalars; other arrays are returned unchanged."""
    return x[()] if isinstance(x, np.ndarray) else x


# ---------------------------------------------------------------------------------------
# Creep coefficients
# ---------------------------------------------------------------------------------------


def seed_creep_coefficients(
    N: float,
    r0: float,
    E: float = E_STEEL,
    nu: float = NU_STEEL,
    C11: float = 1.65,
    C22: float = 1.43,
    C23: float = 0.579,
) -> tuple[float, float, float]:
    """Creep coefficients of the seed two-axle model (vehicles.md section C).

    The contact is taken as a circle with ``ab = (1.5 (1 - nu²) N r0 / E)^(2/3)`` (Hertz
    with ``A + B = 1 / r0``) and the coefficients are written in the E form
    ``f11 = E C11 ab``, ``f22 = E C22 ab``, ``f23 = E C23 (ab)^1.5``. (The C values are
    Kalker's for a/b = 1 scaled by G/E: ``1.65 E/G = 4.29`` against 4.336 in the table.)

    Parameters
    ----------
    N : float
        Normal load per contact [N].
    r0 : float
        Nominal rolling radius [m].
    E : float
        Young's modulus [Pa].
    nu : float
        Poisson's ratio [-].
    C11, C22, C23 : float
        Kalker coefficients in the E form [-].

    Returns
    -------
    f11, f22 : float
        Longitudinal and lateral creep coefficients [N].
    f23 : float
        Lateral/spin coefficient [N m].

    Examples
    --------
    >>> f11, f22, f23 = seed_creep_coefficients(7.971e4, 0.45)
    >>> print(f"{f11:.4g} {f22:.4g} {f23:.4g}")
    1.291e+07 1.119e+07 2.835e+04
    """
    N = check_positive("N", N, "N")
    r0 = check_positive("r0", r0, "m")
    E = check_positive("E", E, "Pa")
    nu = _check_nu(nu)
    C11 = check_positive("C11", C11, "-")
    C22 = check_positive("C22", C22, "-")
    C23 = check_positive("C23", C23, "-")
    ab = (1.5 * (1.0 - nu**2) * N * r0 / E) ** (2.0 / 3.0)
    return E * C11 * ab, E * C22 * ab, E * C23 * ab**1.5


def hertz_coefficients(theta_deg):
    """Hertz coefficients ``(m, n)`` interpolated linearly in theta.

    Parameters
    ----------
    theta_deg : float or array_like
        Angle theta with ``cos(theta) = |B - A| / (A + B)``, 10-90 [deg]. The table
        starts at 10° (an ellipse with axis ratio ≈ 20); smaller angles are refused
        rather than extrapolated.

    Returns
    -------
    m, n : float or ndarray
        Coefficients of the larger and smaller semi-axis [-]; ``m = n = 1`` at 90°.
    """
    th = np.asarray(theta_deg, dtype=float)
    if not np.all(np.isfinite(th)) or np.any(th < 10.0) or np.any(th > 90.0):
        raise ParameterError(f"theta must be in [10, 90] [deg], got {theta_deg!r} deg")
    m = np.interp(th, _HERTZ_THETA_DEG, _HERTZ_M)
    n = np.interp(th, _HERTZ_THETA_DEG, _HERTZ_N)
    return _scalar_out(m), _scalar_out(n)


def hertz_ellipse(N, A, B, E: float = E_STEEL, nu: float = NU_STEEL):
    """Semi-axes of the Hertz contact ellipse.

    ``A + B`` is half the sum of the principal relative curvatures,
    ``cos(theta) = |B - A| / (A + B)`` and each semi-axis is m or n times
    ``[1.5 N (1 - nu²) / (E (A + B))]^(1/3)``, with m, n from :func:`hertz_coefficients`.
    The longer axis lies along the direction of smaller relative curvature.

    Parameters
    ----------
    N : float or array_like
        Normal load [N].
    A, B : float or array_like
        Relative curvature constants in the rolling (x) and lateral (y) directions,
        ``A = (1/R_wheel,x + 1/R_rail,x) / 2`` etc. [1/m]; both > 0.
    E : float
        Young's modulus [Pa].
    nu : float
        Poisson's ratio [-].

    Returns
    -------
    a, b : float or ndarray
        Semi-axes in the rolling (x) and lateral (y) directions [m].

    Examples
    --------
    A sphere-like contact (A = B) gives a circle:

    >>> a, b = hertz_ellipse(1e5, 1.0, 1.0)
    >>> bool(abs(a - b) < 1e-15)
    True
    """
    N = _positive("N", N, "N")
    A = _positive("A", A, "1/m")
    B = _positive("B", B, "1/m")
    E = check_positive("E", E, "Pa")
    nu = _check_nu(nu)
    apb = A + B
    cos_theta = np.abs(B - A) / apb
    m, n = hertz_coefficients(np.degrees(np.arccos(np.clip(cos_theta, 0.0, 1.0))))
    k = (1.5 * N * (1.0 - nu**2) / (E * apb)) ** (1.0 / 3.0)
    # Smaller curvature in x (A <= B) puts the long axis (m) along x.
    a = np.where(A <= B, m, n) * k
    b = np.where(A <= B, n, m) * k
    return _scalar_out(a), _scalar_out(b)


def kalker_coefficients(a_over_b):
    """Kalker's C11, C22, C23, C33 (nu = 0.3), interpolated linearly in the table.

    The table's columns are a/b = 0.1 ... 1.0 and b/a = 0.9 ... 0.1; between columns
    the coefficients are interpolated linearly in a/b (for a <= b) or in b/a (for
    a > b), which returns the table values at the nodes and is continuous at a/b = 1.

    Parameters
    ----------
    a_over_b : float or array_like
        Ratio of the longitudinal to the lateral semi-axis, 0.1-10 [-].

    Returns
    -------
    C11, C22, C23, C33 : float or ndarray
        Kalker coefficients in the G form [-].

    Examples
    --------
    >>> [round(float(c), 4) for c in kalker_coefficients(1.0)]
    [4.336, 3.732, 1.502, 1.184]
    """
    g = np.asarray(a_over_b, dtype=float)
    if not np.all(np.isfinite(g)) or np.any(g < 0.1 - 1e-12) or np.any(g > 10.0 + 1e-9):
        raise ParameterError(f"a_over_b must be in [0.1, 10] [-], got {a_over_b!r}")
    s = np.where(g <= 1.0, g, 2.0 - 1.0 / g)
    return tuple(_scalar_out(np.interp(s, _KALKER_S, row)) for row in _KALKER_TABLE)


def kalker_creep_coefficients(a, b, G: float = G_STEEL):
    """Linear creep coefficients in the G form from the contact semi-axes.

    ``f11 = G ab C11``, ``f22 = G ab C22``, ``f23 = G (ab)^1.5 C23``,
    ``f33 = G (ab)² C33`` with C from :func:`kalker_coefficients` at a/b.

    Parameters
    ----------
    a, b : float or array_like
        Longitudinal and lateral semi-axes [m].
    G : float
        Shear modulus [Pa].

    Returns
    -------
    f11, f22 : float or ndarray
        [N].
    f23 : float or ndarray
        [N m].
    f33 : float or ndarray
        [N m²].
    """
    a = _positive("a", a, "m")
    b = _positive("b", b, "m")
    G = check_positive("G", G, "Pa")
    C11, C22, C23, C33 = kalker_coefficients(a / b)
    ab = a * b
    return G * ab * C11, G * ab * C22, G * ab**1.5 * C23, G * ab**2 * C33


# ---------------------------------------------------------------------------------------
# Creep laws
# ---------------------------------------------------------------------------------------


class CreepLaw:
    """Common interface of the creep laws.

    Subclasses implement ``forces(xi_x, xi_y, phi, N) -> (Fx, Fy, Mz)`` on arrays of
    shape ``(nwheel,)`` (or scalars), with the section C sign (see the module
    docstring): the force the wheel exerts on the rail; the wheel receives the
    negative.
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


class LinearCreep(CreepLaw):
    """Kalker's linear creep law, optionally scaled (``scale=0.5`` is "half creep").

    ``Fx = s f11 xi_x``, ``Fy = s (f22 xi_y + f23 phi)``, ``Mz = s (-f23 xi_y + f33 phi)``
    with ``s = scale``: the section C form, the negative of the ``wheel-rail.md``
    expressions (see the module docstring). No saturation: the forces grow without
    limit, which is the standard assumption of linear stability analysis.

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
    10000.0
    """

    __slots__ = ("f11", "f22", "f23", "f33", "scale", "_sf11", "_sf22", "_sf23", "_sf33")
    name = "linear"

    def __init__(self, f11, f22, f23, f33=0.0, scale: float = 1.0):
        self.f11 = _positive("f11", f11, "N")
        self.f22 = _positive("f22", f22, "N")
        self.f23 = _positive("f23", f23, "N m", allow_zero=True)
        self.f33 = _positive("f33", f33, "N m^2", allow_zero=True)
        self.scale = _in_range("scale", scale, "-", 0.0, 1.0)
        self._sf11 = self.scale * self.f11
        self._sf22 = self.scale * self.f22
        self._sf23 = self.scale * self.f23
        self._sf33 = self.scale * self.f33

    @classmethod
    def from_seed(cls, N, r0, scale: float = 1.0, **kwargs) -> LinearCreep:
        """The seed two-axle coefficients (:func:`seed_creep_coefficients`), f33 = 0."""
        return cls(*seed_creep_coefficients(N, r0, **kwargs), 0.0, scale=scale)

    @classmethod
    def from_ellipse(cls, a, b, G: float = G_STEEL, scale: float = 1.0) -> LinearCreep:
        """Coefficients from the contact semi-axes (:func:`kalker_creep_coefficients`)."""
        return cls(*kalker_creep_coefficients(a, b, G), scale=scale)

    def forces(self, xi_x, xi_y, phi, N=None):
        fx = self._sf11 * xi_x
        fy = self._sf22 * xi_y + self._sf23 * phi
        mz = self._sf33 * phi - self._sf23 * xi_y
        return fx, fy, mz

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
        self.mu = _check_mu(mu)

    def forces(self, xi_x, xi_y, phi, N):
        fx, fy, mz = self.linear.forces(xi_x, xi_y, phi)
        f0 = np.sqrt(fx * fx + fy * fy)
        u = f0 / (self.mu * np.maximum(N, _TINY_LOAD))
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

    Formulas from ``wheel-rail.md`` ("reference") completed from Polach (1999), Vehicle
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
    lateral and spin creepage when ``k_A = k_S = 1``; for large creep ``|F| -> mu Q``.
    Polach's method gives no spin moment: ``Mz`` is returned as zeros. Signs follow the
    section C form, like :class:`LinearCreep`.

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
        self.a = _positive("a", a, "m")
        self.b = _positive("b", b, "m")
        self.mu = _check_mu(mu)
        table = kalker_coefficients(self.a / self.b)
        self.C11 = table[0] if C11 is None else _positive("C11", C11, "-")
        self.C22 = table[1] if C22 is None else _positive("C22", C22, "-")
        self.C23 = table[2] if C23 is None else _positive("C23", C23, "-", allow_zero=True)
        self.G = check_positive("G", G, "Pa")
        self.k_A = _in_range("k_A", k_A, "-", 0.0, 1.0)
        self.k_S = _in_range("k_S", k_S, "-", 0.0, 1.0)
        self.mu_ratio_inf = _in_range("mu_ratio_inf", mu_ratio_inf, "-", 0.0, 1.0)
        self.mu_decay = check_positive("mu_decay", mu_decay, "s/m", allow_zero=True)
        self.speed = None if speed is None else check_positive("speed", speed, "m/s")
        if not isinstance(spin, bool | np.bool_):
            raise ParameterError(f"spin must be true or false, got {spin!r}")
        self.spin = bool(spin)
        self._falling = self.mu_ratio_inf < 1.0 and self.mu_decay > 0.0
        a_, b_, G_ = self.a, self.b, self.G
        k_s = 1.0 + 6.3 * (1.0 - np.exp(-a_ / b_))
        self._eps_pre = np.pi * G_ * a_ * b_ / 4.0
        self._epsm_pre = 8.0 * b_ * np.sqrt(a_ * b_) * G_ * self.C23 / (3.0 * k_s)
        self._fys_pre = 9.0 / 16.0 * a_ * k_s

    def forces(self, xi_x, xi_y, phi, N, speed=None):
        """Creep forces; see :meth:`CreepLaw.forces`.

        ``speed`` [m/s] is the forward speed for the falling friction law (defaults to
        the constructor's ``speed``); it is ignored when friction is constant.
        """
        q = np.maximum(N, _TINY_LOAD)
        if self.spin:
            xi_ys = xi_y + phi * self.a
            xi_yc = np.where(np.abs(xi_ys) > np.abs(xi_y), xi_ys, xi_y)
        else:
            xi_yc = xi_y
        xi_c = np.hypot(xi_x, xi_yc)
        xi = np.hypot(xi_x, xi_y)
        # c * xi, without dividing by a creepage that may be zero
        c_xi = np.hypot(self.C11 * xi_x, self.C22 * xi_y)
        if self._falling:
            v = self.speed if speed is None else speed
            if v is None:
                raise ParameterError(
                    "speed must be given [m/s] when falling friction is on "
                    "(mu_ratio_inf < 1 and mu_decay > 0), got None"
                )
            r = self.mu_ratio_inf
            mu_q = self.mu * ((1.0 - r) * np.exp(-self.mu_decay * v * xi_c) + r) * q
        else:
            mu_q = self.mu * q
        inv_xi_c = 1.0 / np.maximum(xi_c, _TINY)
        eps = self._eps_pre * c_xi * xi_c / (np.maximum(xi, _TINY) * mu_q)
        ka_eps = self.k_A * eps
        f = mu_q * (ka_eps / (1.0 + ka_eps * ka_eps) + np.arctan(self.k_S * eps))
        f *= (2.0 / np.pi) * inv_xi_c
        fx = f * xi_x
        fy = f * xi_y
        if self.spin:
            eps_m = self._epsm_pre * np.abs(xi_yc) / mu_q
            # In terms of d = 1 - delta = 2 / (eps_M² + 1) the bracket has no
            # cancellation near delta = 1: -delta³/3 + delta²/2 - 1/6 = d² (d/3 - 1/2)
            # and 1 - delta² = d (2 - d).
            d = 2.0 / (eps_m * eps_m + 1.0)
            t = d * (2.0 - d)
            bracket = eps_m * d * d * (d / 3.0 - 0.5) + t * np.sqrt(t) / 3.0
            fy = fy + self._fys_pre * mu_q * bracket * phi * inv_xi_c
        return fx, fy, np.zeros_like(fx)

    def __repr__(self) -> str:
        return (
            f"Polach(a={self.a!r}, b={self.b!r}, mu={self.mu!r}, k_A={self.k_A!r}, "
            f"k_S={self.k_S!r}, mu_ratio_inf={self.mu_ratio_inf!r}, "
            f"mu_decay={self.mu_decay!r}, spin={self.spin!r})"
        )


# Commonly quoted Polach (2005) parameter sets. wheel-rail.md marks them "unconfirmed":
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
        a = _positive("a", cfg["a"], "m")
        b = _positive("b", cfg["b"], "m")
        G = check_positive("G", cfg.get("G", G_STEEL), "Pa")
        table = kalker_coefficients(a / b)
        C = [
            _positive(k, cfg[k], "-") if k in cfg else t
            for k, t in zip(("C11", "C22", "C23"), table[:3], strict=True)
        ]
        ab = a * b
        out["f"] = (G * ab * C[0], G * ab * C[1], G * ab**1.5 * C[2], G * ab**2 * table[3])
        out["patch"] = (a, b, G)
    else:
        E = check_positive("E", cfg.get("E", E_STEEL), "Pa")
        nu = _check_nu(cfg.get("nu", NU_STEEL))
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
            _check_mu(config["mu"])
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
    a = _positive("a", a, "m")
    b = _positive("b", b, "m")
    G = check_positive("G", G, "Pa")
    f11 = _positive("f11", f11, "N")
    f22 = _positive("f22", f22, "N")
    f23 = _positive("f23", f23, "N m", allow_zero=True)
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


# ---------------------------------------------------------------------------------------
# Energy, wear and damage
# ---------------------------------------------------------------------------------------


def tgamma(Fx, Fy, xi_x, xi_y, Mz=None, phi=None):
    """Energy dissipated in the contact per metre rolled, ``T gamma``.

    ``|Fx xi_x| + |Fy xi_y|``, plus ``|Mz phi|`` when both ``Mz`` and ``phi`` are given.
    Sign-independent, so it is the same in either creep force convention.

    Parameters
    ----------
    Fx, Fy : array_like, shape (nwheel,)
        Creep forces [N].
    xi_x, xi_y : array_like, shape (nwheel,)
        Creepages [-].
    Mz : array_like, optional
        Spin moment [N m].
    phi : array_like, optional
        Spin creepage [rad/m].

    Returns
    -------
    ndarray, shape (nwheel,)
        T gamma [N] (= J/m).
    """
    t = np.abs(Fx * xi_x) + np.abs(Fy * xi_y)
    if Mz is not None or phi is not None:
        if Mz is None or phi is None:
            raise ParameterError("tgamma needs both Mz [N m] and phi [rad/m], or neither")
        t = t + np.abs(Mz * phi)
    return t


def rcf_damage(tgamma):
    """Rolling contact fatigue damage per axle passage (Whole-Life-Rail-Model type).

    Piecewise in T gamma [N]: 0 below 20 N; ``2.22e-7 Tg - 4.44e-6`` from 20 to 65 N
    (peak ≈ 1.0e-5 at 65 N); ``-9.09e-8 Tg + 1.59e-5`` from 65 to 175 N; 0 above 175 N,
    where wear removes the cracks. The coefficients are the published 3-figure ones;
    the result is clipped at 0 (the second line is -7.5e-9 at 175 N from rounding).
    Another published version starts at 15 N with slope 2e-7; it is not used here.

    Parameters
    ----------
    tgamma : float or array_like
        T gamma [N].

    Returns
    -------
    float or ndarray
        Damage index per axle passage [-].

    Examples
    --------
    >>> float(rcf_damage(20.0)), round(float(rcf_damage(65.0)), 9)
    (0.0, 9.99e-06)
    """
    t = np.asarray(tgamma, dtype=float)
    d = np.where(
        t < 20.0,
        0.0,
        np.where(
            t <= 65.0,
            2.22e-7 * t - 4.44e-6,
            np.where(t <= 175.0, -9.09e-8 * t + 1.59e-5, 0.0),
        ),
    )
    return _scalar_out(np.maximum(d, 0.0))


def usfd_wear_rate(tgamma_over_area):
    """USFD wear rate of rail steel against ``T gamma / A``.

    ``5.3 x`` below x = 10.4 N/mm²; 55.0 up to 77.2 N/mm²; ``61.9 x - 4723`` above
    (mild, severe and catastrophic regimes). The model is defined in these units.

    Parameters
    ----------
    tgamma_over_area : float or array_like
        T gamma divided by the contact area [N/mm²].

    Returns
    -------
    float or ndarray
        Wear rate [µg/(m mm²)]: mass lost per metre rolled per mm² of contact.
    """
    x = np.maximum(np.asarray(tgamma_over_area, dtype=float), 0.0)
    w = np.where(x < 10.4, 5.3 * x, np.where(x <= 77.2, 55.0, 61.9 * x - 4723.0))
    return _scalar_out(w)


# ---------------------------------------------------------------------------------------
# Flange contact and linear-conicity geometry
# ---------------------------------------------------------------------------------------


def flange_force(y, clearance: float = 9.1e-3, stiffness: float = 14.6e6):
    """Dead-band flange contact spring on a wheelset's lateral displacement.

    ``F = -k0 (|y| - delta) sign(y)`` for ``|y| > delta``, else 0: the lateral force on
    the wheelset, restoring it towards the track centre. The defaults (9.1 mm,
    14.6 MN/m) are representative values from the hunting literature.

    Parameters
    ----------
    y : float or array_like, shape (nwheelset,)
        Lateral displacement of the wheelset relative to the track [m].
    clearance : float
        Flangeway clearance delta [m].
    stiffness : float
        Flange contact stiffness k0 [N/m].

    Returns
    -------
    float or ndarray
        Lateral force on the wheelset [N].
    """
    return -stiffness * np.copysign(np.maximum(np.abs(y) - clearance, 0.0), y)


def kinematic_wavelength(r0, e, conicity):
    """Klingel's kinematic wavelength ``Lambda = 2 pi sqrt(r0 e / lambda)``.

    Parameters
    ----------
    r0 : float or array_like
        Nominal rolling radius [m].
    e : float or array_like
        Half distance between the contact points [m].
    conicity : float or array_like
        (Equivalent) conicity [-], > 0.

    Returns
    -------
    float or ndarray
        Wavelength [m]; a free wheelset at speed V oscillates at ``V / Lambda``.

    Examples
    --------
    >>> round(float(kinematic_wavelength(0.45, 0.7, 0.2)), 3)
    7.885
    """
    r0 = _positive("r0", r0, "m")
    e = _positive("e", e, "m")
    lam = _positive("conicity", conicity, "-")
    return 2.0 * np.pi * np.sqrt(r0 * e / lam)


def contact_angle_parameter(ac, conicity, lambda0):
    """Contact angle parameter ``epsilon = ac (lambda - lambda0)`` (vehicles.md C).

    Parameters
    ----------
    ac : float
        Contact angle constant [-] (50.7 for the seed model).
    conicity : float or array_like
        Wheel conicity lambda [-].
    lambda0 : float
        Base cone angle [-].

    Returns
    -------
    float or ndarray
        epsilon [-].
    """
    ac = check_positive("ac", ac, "-")
    lam = _positive("conicity", conicity, "-")
    lambda0 = check_positive("lambda0", lambda0, "-", allow_zero=True)
    return ac * (lam - lambda0)


def gravitational_stiffness(epsilon, e, N, f23, r0):
    """Lateral gravitational stiffness of a wheelset with spin, ``(2 eps/e)(N - f23/r0)``.

    The lateral force on the wheelset is ``-k y`` with k this value (vehicles.md C:
    ``-(2 eps / e)(N - f23 / r0) y``); the spin term ``f23 / r0`` lowers the stiffness.

    Parameters
    ----------
    epsilon : float or array_like
        Contact angle parameter [-] (:func:`contact_angle_parameter`).
    e : float
        Half distance between the contact points [m].
    N : float or array_like
        Normal load per contact [N].
    f23 : float or array_like
        Lateral/spin creep coefficient [N m].
    r0 : float
        Nominal rolling radius [m].

    Returns
    -------
    float or ndarray
        Stiffness per wheelset [N/m]; positive (restoring) when ``N > f23 / r0``.
    """
    epsilon = _finite("epsilon", epsilon, "-")
    e = check_positive("e", e, "m")
    N = _positive("N", N, "N")
    f23 = _positive("f23", f23, "N m", allow_zero=True)
    r0 = check_positive("r0", r0, "m")
    return _scalar_out(np.asarray(2.0 * epsilon / e * (N - f23 / r0)))
