"""railmj.networks.analytic: the package's own ideal linear models against the closed
forms of a single-degree-of-freedom oscillator: eigenvalues, the exact step and harmonic
responses, frequency responses with a network (a spring and damper in series, an
inerter) on a location vector, and the refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railmj.core.errors import ParameterError
from railmj.networks.analytic import Harmonic, LinearModel, Step
from railmj.networks.layouts import layout

M, C, K = 100.0, 400.0, 4.0e5  # kg, N s/m, N/m: omega_n = 63.2 rad/s, zeta = 0.0316


def _sdof(c=C):
    return LinearModel(np.array([[M]]), np.array([[c]]), np.array([[K]]), {"F": np.array([1.0])})


def test_eigenvalues_of_a_damped_oscillator():
    wn, zeta = math.sqrt(K / M), C / (2 * math.sqrt(K * M))
    want = -zeta * wn + 1j * wn * math.sqrt(1 - zeta**2)
    ev = _sdof().eigenvalues()
    assert len(ev) == 2
    assert min(abs(ev - want)) < 1e-9 * wn and min(abs(ev - want.conjugate())) < 1e-9 * wn


def test_step_response_is_exact():
    """Undamped: ``q = F/k (1 - cos wn t)``, ``v = F/k wn sin``, ``a = F/m cos``."""
    F = 250.0
    wn = math.sqrt(K / M)
    t = np.arange(2000) * 1e-3
    r = _sdof(c=0.0).response(t, {"F": Step(F)})
    np.testing.assert_allclose(r["q"][:, 0], F / K * (1 - np.cos(wn * t)), atol=1e-12)
    np.testing.assert_allclose(r["v"][:, 0], F / K * wn * np.sin(wn * t), atol=1e-10)
    np.testing.assert_allclose(r["a"][:, 0], F / M * np.cos(wn * t), atol=1e-8)


def test_harmonic_response_is_exact():
    """Undamped, from rest, ``F sin(w t)`` away from resonance:
    ``q = F/(k - m w²) (sin w t - (w/wn) sin wn t)``."""
    F, f = 100.0, 3.0
    w, wn = 2 * math.pi * f, math.sqrt(K / M)
    t = np.arange(1500) * 2e-3
    r = _sdof(c=0.0).response(t, {"F": Harmonic(F, f)})
    want = F / (K - M * w * w) * (np.sin(w * t) - (w / wn) * np.sin(wn * t))
    np.testing.assert_allclose(r["q"][:, 0], want, atol=1e-12)
    assert Harmonic(2.0, 1.0, math.pi / 2)(0.0) == pytest.approx(2.0)


def test_frequency_response_of_the_oscillator():
    f = np.array([0.5, 5.0, 10.06, 30.0])
    w = 2 * np.pi * f
    H = 1.0 / (K - M * w**2 + 1j * w * C)
    m = _sdof()
    np.testing.assert_allclose(m.frequency_response(f, "F", 0), H, rtol=1e-10)
    np.testing.assert_allclose(m.frequency_response(f, "F", 0, "a"), -(w**2) * H, rtol=1e-10)


def test_a_series_spring_damper_network_adds_its_dynamic_stiffness():
    """A network on the extension u.q adds ``u uᵀ s Y(s)``: for k2 — c2,
    ``s Y = s k2 c2 / (s c2 + k2)``; with u = [2] it counts four times."""
    k2, c2 = 2e5, 3e3
    m = _sdof()
    m.add_network(layout("maxwell", k=k2, c=c2), [2.0])
    f = np.array([0.3, 2.0, 8.0, 25.0])
    s = 2j * np.pi * f
    Z = s * k2 * c2 / (s * c2 + k2)
    want = 1.0 / (K + M * s**2 + s * C + 4 * Z)
    np.testing.assert_allclose(m.frequency_response(f, "F", 0), want, rtol=1e-10)
    assert m.first_order()[0].shape == (3, 3)  # one internal state


def test_an_inerter_network_adds_mass():
    b = 300.0
    m = LinearModel(np.array([[M]]), np.zeros((1, 1)), np.array([[K]]))
    m.add_network(layout("Ly2", Ky=0.0, c=0.0, bp=b), [1.0])
    ev = m.eigenvalues()
    np.testing.assert_allclose(sorted(ev.imag), [-math.sqrt(K / (M + b)), math.sqrt(K / (M + b))],
                               rtol=1e-12)  # fmt: skip


def test_refusals():
    m = _sdof()
    with pytest.raises(ParameterError, match=r"location vector .* shape \(1,\)"):
        m.add_network(layout("spring", k=1.0), [1.0, 0.0])
    t = np.arange(10) * 1e-3
    with pytest.raises(ParameterError, match=r"unknown input 'G'; inputs are \['F'\]"):
        m.response(t, {"G": Step(1.0)})
    with pytest.raises(ParameterError, match="uniformly spaced times starting at 0"):
        m.response(t + 1.0, {"F": Step(1.0)})
    with pytest.raises(ParameterError, match="at least two time points"):
        m.response(np.array([0.0]), {"F": Step(1.0)})
    with pytest.raises(ParameterError, match="unknown input"):
        m.frequency_response([1.0], "G", 0)
