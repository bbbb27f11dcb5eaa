"""The map command's plan before any work: the default grid of a rotor follows the case
(its rotor speed and lag damper, not one full-scale rotor's numbers), and the time
estimate uses the cost of the kind of map it is. The estimate's constants are measured
(``benchmarks/bench_map.py`` prints the estimate beside the time); here only what follows
from the definitions is checked."""

from __future__ import annotations

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade import cli
from floquet_blade.commands.map import rotor_default_grid
from floquet_blade.maps import sweep
from floquet_blade.maps.grid import _Spec, parse_grid


def _values(spec: str) -> np.ndarray:
    return np.asarray(parse_grid(spec, "--axis"), dtype=float)


@pytest.mark.parametrize("name", ["hammond1974", "air_resonance", "hammond1974_elastic"])
def test_the_default_rotor_grid_is_relative_to_the_case(name):
    case = fb.load_case(name)
    g = rotor_default_grid(case)
    om = _values(g["omega"])
    assert om.size == 56
    assert om[0] == pytest.approx(0.25 * case.rotor.omega, rel=1e-5)
    assert om[-1] == pytest.approx(3.0 * case.rotor.omega, rel=1e-5)
    c = _values(g["lag_damper.c"])
    assert c.size == 9 and c[0] == 0.0
    assert c[-1] == pytest.approx(2.0 * case.rotor.lag_damper.c, rel=1e-5)


def test_a_rotor_without_a_viscous_damper_has_no_damper_axis():
    case = fb.load_case("hammond1974").with_(**{"lag_damper.c": 0.0})
    assert set(rotor_default_grid(case)) == {"omega"}


def test_a_rotor_at_rest_has_no_default_speeds(tmp_path, capsys):
    # rotor.omega = 0 would make 56 speeds of 0: refused, naming the field and the way out
    assert cli.main(["coleman", "hammond1974", "--set", "rotor.omega=0", "--no-plot",
                     "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "rotor.omega = 0.0 is invalid" in err and "--omega" in err


def test_coleman_default_speeds_are_the_maps(tmp_path, capsys):
    # the model rotor of the air-resonance case turns at 75.4 rad/s: its Coleman diagram
    # by default spans 18.85 to 226.2 rad/s (the old fixed 5:60 missed its operating speed)
    assert cli.main(["coleman", "air_resonance", "--no-plot", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "18.85" in out and "226.2" in out


@pytest.mark.parametrize("name, kind", [
    ("ch34", "blade"), ("ch34_lag", "elastic lag"), ("hammond1974", "rotor"),
    ("hammond1974_elastic", "elastic rotor"), ("air_resonance", "air resonance"),
    ("articulated", "flap-lag"),
])
def test_each_bundled_case_has_its_kind_of_estimate(name, kind):
    case = fb.load_case(name)
    spec = _Spec(case, ("mu",), (np.array([0.1]),), None, None, 36)
    assert sweep.map_kind(spec) == kind


def test_the_state_count_of_an_elastic_lag_blade_counts_its_lag_modes():
    case = fb.load_case("ch34_lag")
    spec = _Spec(case, ("mu",), (np.array([0.2]),), None, None, 36)
    assert sweep._guess_n(spec) == fb.build_system(case.with_(mu=0.2)).n == 8


def test_the_estimate_scales_with_points_workers_and_states():
    per, n_ref = sweep.SECONDS_PER_POINT_OF["rotor"]
    start = sweep.SECONDS_TO_START
    one = sweep.estimate(1000, n_ref, 1, "rotor")["seconds"] - start
    assert one == pytest.approx(1000 * per, rel=1e-12)
    two = sweep.estimate(1000, n_ref, 2, "rotor")["seconds"] - start
    assert two == pytest.approx(one / 2, rel=1e-12)
    big = sweep.estimate(1000, 2 * n_ref, 1, "rotor")["seconds"] - start
    assert big == pytest.approx(8 * one, rel=1e-12)            # products of n x n: n^3
    small = sweep.estimate(1000, 2, 1, "rotor")["seconds"] - start
    assert small == pytest.approx(one / 2, rel=1e-12)         # never below half
    # and what the command prints is estimate_map's
    case = fb.load_case("hammond1974")
    axes = {k: _values(v) for k, v in rotor_default_grid(case).items()}
    est = sweep.estimate_map(case, axes, 2)
    n = fb.build_rotor(case).n
    assert est["seconds"] == pytest.approx(sweep.estimate(56 * 9, n, 2, "rotor")["seconds"])
