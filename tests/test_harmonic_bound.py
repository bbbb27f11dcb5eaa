"""A model's bound on the harmonics of ``A(psi)`` (``PeriodicSystem(harmonics=K)``).

Truth: the FFT of 256 even samples of ``A`` (it sees harmonics up to 127 unaliased). The
rotor on its hub declares ``harmonics = 2`` exactly when its mass matrix's Schur complement
on the hub is constant in ``psi`` (``Nb >= 3`` blades alike in ``S_b^2 / I_b``, or for
elastic blades in ``S . M_k^-1 S`` of their modes,
with or without the fuselage's roll and pitch, ``docs/ground-resonance.md``); the FFT must
then show nothing above harmonic 2 beyond round-off (1e-13 of the largest harmonic). Where
the bound is not declared (a heavier or lighter blade, two blades) the FFT shows harmonics
above 2, so a declaration there would be wrong. With the bound the first step guess takes 16 samples instead of 64;
everything else is as without it (the same step counts, multipliers to round-off).
"""

from __future__ import annotations

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade.engine.steps import probe_size
from floquet_blade.errors import InputError

HAMMOND = fb.load_case("hammond1974")
DECLARED = {
    "all dampers": HAMMOND,
    "blade 4's damper off": HAMMOND.with_(**{"blades.4.lag_damper.c": 0.0}),
    "lag dampers off": HAMMOND.with_(**{"lag_damper.c": 0.0}),
    "elastomeric dampers": HAMMOND.with_(**{"lag_damper.model": "elastomeric",
                                            "lag_damper.c": (4000.0, 2000.0),
                                            "lag_damper.k": (2.0e5, 1.0e5)}),
    "five blades, anisotropic hub": HAMMOND.with_(**{"rotor.blades": 5, "k_y": 9.0e5}),
    # mistuned in a pair of neighbours: sum_k w_k exp(2 i psi_k) = w - w + w' - w' = 0
    # (exp(i psi_k) would not vanish: the bound is on the second harmonic, not the first)
    "blades 3 and 4 heavier": HAMMOND.with_(**{"blades.3.mass_scale": 1.05,
                                               "blades.4.mass_scale": 1.05}),
    "fuselage roll and pitch": HAMMOND.with_(I_roll=5000.0, k_roll=2.0e6, c_roll=1.0e4,
                                             I_pitch=20000.0, k_pitch=5.0e6, c_pitch=2.0e4,
                                             height=1.5),
}
ELASTIC = fb.load_case("hammond1974_elastic")
DECLARED.update({
    "elastic blades, blade 4's damper off": ELASTIC.with_(**{"blades.4.lag_damper.c": 0.0}),
    "elastic blades, fuselage roll": ELASTIC.with_(I_roll=5000.0, k_roll=2.0e6, c_roll=1.0e4,
                                                   height=1.5),
})
UNDECLARED = {
    # a stiffer blade has other mode shapes, so other modal masses and moments
    "elastic blades, blade 3 stiffer in lag": ELASTIC.with_(**{"blades.3.EI_lag": 9.0e5}),
    "elastic blades, blade 2 five per cent heavier": ELASTIC.with_(
        **{"blades.2.mass_scale": 1.05}),
    "blade 2 five per cent heavier": HAMMOND.with_(**{"blades.2.mass_scale": 1.05}),
    "two blades": HAMMOND.with_(**{"rotor.blades": 2}),
    # opposite blades alike: sum_k w_k exp(i psi_k) = 0 but sum_k w_k exp(2 i psi_k)
    # = 2 (w - w') is not
    "blades 2 and 4 heavier": HAMMOND.with_(**{"blades.2.mass_scale": 1.05,
                                               "blades.4.mass_scale": 1.05}),
    "fuselage roll, blade 3 lighter": HAMMOND.with_(I_roll=5000.0, k_roll=2.0e6, c_roll=1.0e4,
                                                    height=1.5,
                                                    **{"blades.3.mass_scale": 0.97}),
}


def harmonic_content(sys, m=256):
    """Largest |FFT coefficient| of each harmonic over the entries, relative to the largest."""
    psi = 2 * np.pi * np.arange(m) / m
    A = np.asarray(sys.sample(psi)).reshape(m, -1)
    F = np.abs(np.fft.rfft(A, axis=0)).max(axis=1)
    return F / F.max()


@pytest.mark.parametrize("name", sorted(DECLARED))
@pytest.mark.parametrize("omega", [8.0, 26.0, 55.0])
def test_declared_bound_holds(name, omega):
    sys = fb.build_rotor(DECLARED[name].with_(omega=omega))
    assert sys.harmonics == 2
    F = harmonic_content(sys)
    assert F[2] > 1e-6                       # the bound is attained (not a loose one)
    assert F[3:].max() < 1e-13, F[3:8]


@pytest.mark.parametrize("name", sorted(UNDECLARED))
def test_no_bound_where_higher_harmonics_exist(name):
    sys = fb.build_rotor(UNDECLARED[name].with_(omega=26.0))
    assert sys.harmonics is None
    assert harmonic_content(sys)[3:].max() > 1e-10


def test_map_batch_declares_the_bound_of_its_rotors():
    from floquet_blade.rotor.hub import build_rotor_batch

    base = DECLARED["blade 4's damper off"]
    pts = [{"omega": 20.0, "lag_damper.c": 0.0}, {"omega": 30.0, "lag_damper.c": 3000.0}]
    assert build_rotor_batch(base, pts).harmonics == 2
    assert build_rotor_batch(UNDECLARED["two blades"], pts).harmonics is None
    assert build_rotor_batch(DECLARED["elastic blades, blade 4's damper off"],
                             pts).harmonics == 2


def test_results_with_and_without_the_bound_agree():
    sys = fb.build_rotor(DECLARED["blade 4's damper off"].with_(omega=26.0))
    plain = fb.PeriodicSystem(sys.A, sys.period, vectorized=True)
    assert plain.harmonics is None
    for rtol in (1e-6, 1e-9):
        a, b = fb.floquet(sys, rtol=rtol), fb.floquet(plain, rtol=rtol)
        assert a.status == b.status == 0 and a.steps == b.steps
        # 48 fewer samples of A (16 instead of 64 for the first guess)
        assert b.nfev - a.nfev == probe_size() - probe_size(2) == 48
        # the balancing and the trapezoid trace come from other samples: round-off only
        scale = np.max(np.abs(b.multipliers))
        assert np.max(np.abs(a.multipliers - b.multipliers)) <= 1e-12 * scale
        assert a.trace_integral == pytest.approx(b.trace_integral, rel=1e-13, abs=1e-13)


def test_map_with_the_bound_equals_the_per_point_results():
    base = DECLARED["blade 4's damper off"]
    omega, c = [12.0, 26.0, 48.0], [0.0, 4000.0]
    m = fb.stability_map(base, omega=omega, **{"lag_damper.c": c}, progress=False, workers=1)
    for i, w in enumerate(omega):
        for j, cj in enumerate(c):
            res = fb.floquet(fb.build_rotor(base.with_(omega=w, **{"lag_damper.c": cj})),
                             rtol=1e-4)
            # the map's tolerance is 1e-4; both carry the same automatic steps
            assert m.spectral_radius[i, j] == pytest.approx(res.spectral_radius, rel=1e-12)


def test_probe_sizes():
    assert [probe_size(k) for k in (None, 0, 2, 7, 8, 15, 16, 100)] == \
        [64, 16, 16, 16, 32, 32, 64, 64]


@pytest.mark.parametrize("bad", [-1, 1.5, "2", True])
def test_bad_bound_is_refused_naming_it(bad):
    with pytest.raises(InputError, match="harmonics"):
        fb.PeriodicSystem(lambda t: np.zeros((2, 2)), 2 * np.pi, harmonics=bad)
    with pytest.raises(InputError, match="harmonics"):
        fb.floquet_batch(lambda t: np.zeros((1, t.size, 2, 2)), 2 * np.pi, n=2, harmonics=bad)
