"""railmj.core.constants: each default defined once agrees with what the docs state and
with the shipped vehicle file, and the modules that take a default take this one."""

from __future__ import annotations

import inspect

import pytest

from railmj.core import constants as K
from railmj.core.tables import load_toml
from railmj.vehicles import default_vehicle_file


@pytest.fixture(scope="module")
def two_axle():
    return load_toml(default_vehicle_file("two-axle"))


def test_physical_constants():
    assert K.GRAVITY == 9.81  # the reference vehicles' g (docs, tests/reference)
    assert K.STANDARD_GRAVITY == 9.80665  # CGPM 1901
    assert K.G_STEEL == pytest.approx(K.E_STEEL / (2 * (1 + K.NU_STEEL)), rel=1e-15)
    assert K.G_STEEL == pytest.approx(76.9e9, rel=1e-3)  # "≈ 76.9 GPa"
    assert 0.3 <= K.MU <= 0.6 and K.MU_ASSESSMENT < K.MU <= K.MU_MAX == 1.5
    assert K.DT_MAX == pytest.approx(1 / (20.0 * 25))  # 25 steps per period at 20 Hz


def test_the_shipped_two_axle_file_uses_the_defaults(two_axle):
    c = two_axle["contact"]
    assert c["youngs_modulus"] == K.E_STEEL and c["poisson_ratio"] == K.NU_STEEL
    assert c["mu"] == K.MU
    assert c["flange_clearance"] == K.FLANGE_CLEARANCE
    assert two_axle["inerter"]["radius"] == K.FLYWHEEL_RADIUS


def test_flange_defaults_are_the_literature_values():
    # ../shared/reference/wheel-rail.md: delta ≈ 9.1 mm, k0 ≈ 14.6 MN/m
    assert K.FLANGE_CLEARANCE == 9.1e-3 and K.FLANGE_STIFFNESS == 14.6e6


def _default(fn, name):
    return inspect.signature(fn).parameters[name].default


def test_the_modules_take_these_defaults():
    from railmj.contact.coefficients import hertz_ellipse, kalker_creep_coefficients
    from railmj.contact.linear_wheelset import LinearWheelset, flange_force
    from railmj.networks.realise import InerterCoupling

    assert _default(flange_force, "clearance") == K.FLANGE_CLEARANCE
    assert _default(flange_force, "stiffness") == K.FLANGE_STIFFNESS
    assert LinearWheelset.__dataclass_fields__["mu"].default == K.MU
    assert LinearWheelset.__dataclass_fields__["flange_clearance"].default == K.FLANGE_CLEARANCE
    assert InerterCoupling().radius == K.FLYWHEEL_RADIUS
    assert _default(hertz_ellipse, "E") == K.E_STEEL and _default(hertz_ellipse, "nu") == 0.3
    assert _default(kalker_creep_coefficients, "G") == K.G_STEEL
