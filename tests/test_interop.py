"""python-control interop: frozen snapshots and the monodromy as a discrete system."""

from __future__ import annotations

from types import SimpleNamespace

import control
import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade.engine.interop import frozen_statespace, monodromy_statespace


def flap(gamma=12.0, p=1.0, mu=0.0):
    # rigid flap in forward flight (docs/model.md section 4, no reversed flow):
    # beta'' + gamma/8 (1 + 4/3 mu sin psi) beta' + (p^2 + gamma/8 (4/3 mu cos psi + mu^2 sin 2 psi)) beta = 0
    def A(psi):
        c = gamma / 8 * (1 + 4 / 3 * mu * np.sin(psi))
        k = p**2 + gamma / 8 * (4 / 3 * mu * np.cos(psi) + mu**2 * np.sin(2 * psi))
        return np.array([[0.0, 1.0], [-k, -c]])

    return fb.PeriodicSystem(A, 2 * np.pi, name="flap")


def test_frozen_statespace_defaults_and_poles():
    sys = flap(mu=0.3)
    ss = frozen_statespace(sys, 0.4)
    assert isinstance(ss, control.StateSpace)
    assert ss.dt == 0 and ss.nstates == 2 and ss.ninputs == 1 and ss.noutputs == 2
    np.testing.assert_array_equal(ss.A, sys(0.4))
    np.testing.assert_array_equal(ss.B, np.zeros((2, 1)))
    np.testing.assert_array_equal(ss.C, np.eye(2))
    np.testing.assert_array_equal(ss.D, np.zeros((2, 1)))
    np.testing.assert_allclose(
        np.sort_complex(control.poles(ss)), np.sort_complex(np.linalg.eigvals(sys(0.4))), atol=1e-14
    )


def test_frozen_statespace_custom_io_gives_the_transfer_function():
    # hover flap with a unit moment input on beta'': G(s) = 1 / (s^2 + gamma/8 s + 1); G(0) = 1
    sys = flap(gamma=8.0)
    ss = frozen_statespace(sys, 0.0, B=[[0.0], [1.0]], C=[[1.0, 0.0]])
    assert ss.ninputs == 1 and ss.noutputs == 1
    assert float(np.real(control.dcgain(ss))) == pytest.approx(1.0, rel=1e-12)
    s = 0.3j
    assert complex(ss(s)) == pytest.approx(1 / (s**2 + s + 1), rel=1e-12)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"B": np.zeros((3, 1))}, "B"),
        ({"C": np.zeros((1, 3))}, "C"),
        ({"D": np.zeros((5, 5))}, "D"),
        ({"B": [[np.nan], [0.0]]}, "B"),
        ({"t": [0.0, 1.0]}, "t"),
        ({"t": np.nan}, "t"),
    ],
)
def test_frozen_statespace_bad_input(kwargs, field):
    args = {"t": 0.0} | kwargs
    with pytest.raises(fb.InputError) as e:
        frozen_statespace(flap(), **args)
    assert e.value.field == field


def test_monodromy_statespace_from_a_stand_in_result():
    # Q = rotation by 0.7 rad scaled by 0.9 and a real multiplier -0.2: control.damp maps the
    # discrete poles through s = log(z)/T, so exp(-zeta wn T) = |z| (python-control's
    # definition of damp for dt > 0).
    T = 2 * np.pi
    c, s = 0.9 * np.cos(0.7), 0.9 * np.sin(0.7)
    Q = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, -0.2]])
    ss = monodromy_statespace(SimpleNamespace(monodromy=Q, system=SimpleNamespace(period=T)))
    assert ss.dt == T and ss.nstates == 3
    wn, zeta, poles = control.damp(ss, doprint=False)
    np.testing.assert_allclose(np.sort(np.abs(poles)), [0.2, 0.9, 0.9], rtol=1e-14)
    np.testing.assert_allclose(np.sort(np.exp(-zeta * wn * T)), [0.2, 0.9, 0.9], rtol=1e-12)


def test_monodromy_statespace_damp_gives_multiplier_magnitudes():
    # Flap in forward flight (mu = 0.3, gamma = 12): control.damp on the discrete system
    # reproduces |multipliers| of the Floquet result (same matrix, round-off only).
    res = fb.floquet(flap(mu=0.3))
    ss = monodromy_statespace(res)
    assert ss.dt == pytest.approx(2 * np.pi, rel=1e-15)
    wn, zeta, poles = control.damp(ss, doprint=False)
    np.testing.assert_allclose(np.sort(np.abs(poles)), np.sort(np.abs(res.multipliers)), rtol=1e-10)
    np.testing.assert_allclose(np.sort(np.exp(-zeta * wn * 2 * np.pi)), np.sort(np.abs(res.multipliers)), rtol=1e-9)
    # and the result's own converter agrees
    ss2 = res.to_statespace()
    np.testing.assert_allclose(ss2.A, ss.A)
    assert ss2.dt == ss.dt


def test_monodromy_statespace_bad_input():
    with pytest.raises(fb.InputError) as e:
        monodromy_statespace(object())
    assert e.value.field == "result"
    with pytest.raises(fb.InputError) as e:
        monodromy_statespace(SimpleNamespace(monodromy=np.eye(2)))
    assert e.value.field == "result"
    with pytest.raises(fb.InputError) as e:
        monodromy_statespace(SimpleNamespace(monodromy=np.eye(2), period=-1.0))
    assert e.value.field == "period"
    with pytest.raises(fb.InputError) as e:
        monodromy_statespace(SimpleNamespace(monodromy=np.ones((2, 3)), period=1.0))
    assert e.value.field == "monodromy"
    with pytest.raises(fb.InputError) as e:
        monodromy_statespace(SimpleNamespace(monodromy=np.eye(2) * 1j, period=1.0))
    assert e.value.field == "monodromy"
