"""Energy dissipated in the contact (Tγ), rolling-contact-fatigue damage and wear."""

from __future__ import annotations

import numpy as np

from railmj.core.errors import ParameterError
from railmj.core.schema import scalar_out

__all__ = ["rcf_damage", "tgamma", "usfd_wear_rate"]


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
    return scalar_out(np.maximum(d, 0.0))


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
    return scalar_out(w)
