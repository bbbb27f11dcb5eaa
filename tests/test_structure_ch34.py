"""The calibrated CH-34 case against CR-2379 (targets and tolerances of the CH-34 issue:
first bending and torsion within 3 % of Table 2, 2-mode x_crit within 15 % of 0.089 m,
FE x_crit inside 0.050-0.061 m, 2 + 2 modes near 0.057 m, taken here as within 10 %)."""

import numpy as np
import pytest

from floquet_blade.cases import load_case
from floquet_blade.structure import critical_eccentricity, modes


@pytest.fixture(scope="module")
def ch34():
    return load_case("cases/ch34.toml")


def test_labelled_calibrated_and_published_data(ch34):
    assert ch34.calibrated and "CALIBRATED" in ch34.notes
    ro, bl = ch34.rotor, ch34.blade
    assert (ro.radius, ro.hinge_offset, ro.omega, ro.blades) == (8.534, 0.3048, 23.1, 4)
    # NASA TN D-4632: flap inertia about the hinge 1714 kg m^2, mass moment 313 kg m
    L = ro.radius - ro.hinge_offset
    assert bl.mass * L**3 / 3 == pytest.approx(1714, rel=0.005)
    assert bl.mass * L**2 / 2 == pytest.approx(313, rel=0.005)


def test_table2_first_frequencies(ch34):
    res = modes(ch34, 1, 1)
    assert res.frequencies[0] == pytest.approx(25.2, rel=0.03)
    assert res.frequencies[1] == pytest.approx(173.6, rel=0.03)


def test_critical_eccentricities(ch34):
    assert critical_eccentricity(ch34, 1, 1) == pytest.approx(0.089, rel=0.15)
    assert critical_eccentricity(ch34, 2, 2) == pytest.approx(0.057, rel=0.10)
    assert 0.050 <= critical_eccentricity(ch34, None, None) <= 0.061
