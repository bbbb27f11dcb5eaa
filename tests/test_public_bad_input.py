"""Bad input to the public functions is an error naming the field (never a numpy
traceback from inside), found by calling each with wrong types and shapes; and the Lock
number of a rigid-blade case from its own ``I_b`` (a closed form)."""

from __future__ import annotations

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade.errors import FloquetBladeError


@pytest.fixture(scope="module")
def cases():
    return {k: fb.load_case(k) for k in ("ch34", "hammond1974", "articulated")}


@pytest.mark.parametrize("call, field", [
    (lambda c: fb.frozen_azimuth(c["ch34"], mu=0.3, psi="a"), "psi"),
    (lambda c: fb.fan_plot(c["ch34"], omegas="a"), "omegas"),
    (lambda c: fb.fan_plot(c["ch34"], omegas=[[1.0, 2.0]]), "omegas"),
    (lambda c: fb.lock_number(c["hammond1974"]), "aero.rho"),     # no [aero] table
    (lambda c: fb.section_loads(np.zeros(3), np.zeros(2), np.zeros(3)), "theta, U_T, U_P"),
    (lambda c: fb.section_loads("a", 0.75, 0.05), "theta"),
    (lambda c: fb.build_system(c["ch34"], kappa="0.5"), "kappa"),
])
def test_bad_input_is_an_error_naming_the_field(cases, call, field):
    with pytest.raises(FloquetBladeError) as e:
        call(cases)
    assert e.value.field == field


def test_lock_number_of_a_rigid_blade_uses_its_flap_inertia(cases):
    # gamma = rho a c(0.75 R) R^4 / I_b, with the case's own I_b (the mass distribution of
    # a rigid blade is not given); the flap-lag blade the case builds has the same gamma
    case = cases["articulated"]
    _m, _S, I_b = case.rigid_blade()
    R = case.rotor.radius
    want = case.aero.rho * case.aero.lift_slope * float(case.blade.at("chord", 0.75 * R)) \
        * R ** 4 / I_b
    assert fb.lock_number(case) == pytest.approx(want, rel=1e-14)
    blade = fb.flap_lag_from_case(case)[0]
    assert blade.gamma == pytest.approx(want, rel=1e-14)
    assert want == pytest.approx(9.0514, abs=5e-4)  # 1.225 * 5.73 * 0.4167 * 8.534^4 / 1714
