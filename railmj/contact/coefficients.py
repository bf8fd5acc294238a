"""Creep coefficients: the seed model's E form, Hertz's contact ellipse and Kalker's
linear-theory coefficients (tables for nu = 0.3)."""

from __future__ import annotations

import numpy as np

from railmj.core.constants import E_STEEL, G_STEEL, NU_STEEL
from railmj.core.errors import ParameterError
from railmj.core.schema import check_nu, check_positive, check_positive_array, scalar_out

__all__ = [
    "hertz_coefficients",
    "hertz_ellipse",
    "kalker_coefficients",
    "kalker_creep_coefficients",
    "seed_creep_coefficients",
]

# Kalker's coefficients for nu = 0.3 (docs/contact.md). Columns a/b = 0.1 ... 1.0, then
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

# Hertz coefficients m, n against theta, cos(theta) = |B - A| / (A + B) (docs/contact.md).
_HERTZ_THETA_DEG = np.array([10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0])
_HERTZ_M = np.array([6.612, 3.778, 2.731, 2.130, 1.754, 1.486, 1.284, 1.128, 1.0])
_HERTZ_N = np.array([0.319, 0.408, 0.493, 0.567, 0.641, 0.717, 0.802, 0.893, 1.0])


def seed_creep_coefficients(
    N: float,
    r0: float,
    E: float = E_STEEL,
    nu: float = NU_STEEL,
    C11: float = 1.65,
    C22: float = 1.43,
    C23: float = 0.579,
) -> tuple[float, float, float]:
    """Creep coefficients of the seed two-axle model (docs/two_axle.md).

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
    nu = check_nu(nu)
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
    return scalar_out(m), scalar_out(n)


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
    N = check_positive_array("N", N, "N")
    A = check_positive_array("A", A, "1/m")
    B = check_positive_array("B", B, "1/m")
    E = check_positive("E", E, "Pa")
    nu = check_nu(nu)
    apb = A + B
    cos_theta = np.abs(B - A) / apb
    m, n = hertz_coefficients(np.degrees(np.arccos(np.clip(cos_theta, 0.0, 1.0))))
    k = (1.5 * N * (1.0 - nu**2) / (E * apb)) ** (1.0 / 3.0)
    # Smaller curvature in x (A <= B) puts the long axis (m) along x.
    a = np.where(A <= B, m, n) * k
    b = np.where(A <= B, n, m) * k
    return scalar_out(a), scalar_out(b)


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
    return tuple(scalar_out(np.interp(s, _KALKER_S, row)) for row in _KALKER_TABLE)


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
    a = check_positive_array("a", a, "m")
    b = check_positive_array("b", b, "m")
    G = check_positive("G", G, "Pa")
    C11, C22, C23, C33 = kalker_coefficients(a / b)
    ab = a * b
    return G * ab * C11, G * ab * C22, G * ab**1.5 * C23, G * ab**2 * C33
