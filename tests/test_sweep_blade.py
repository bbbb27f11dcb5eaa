"""Stability maps of a blade case: every map point is the single-point analysis, on any executor.

The truth for each point is ``fb.analyze`` of the same case at that point (its own,
unbatched Floquet integration with the same method and step count); agreement to 1e-9
relative is what two orderings of the same floating-point products support. The
Houbolt-Brooks check compares with the structure's critical eccentricity (docs/model.md section
6, CR-2379 Eqs. 18-21): beyond it the Houbolt-Brooks generalized mass is indefinite, so a
divergent (real, growing) solution appears, while the second-order formulation has no such
limit.
"""

from __future__ import annotations

import dataclasses

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade import cli
from floquet_blade.rotor.blade_system import analyze
from floquet_blade.maps.result import MapResult

STEPS = 256


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.fixture(scope="module")
def case():
    # the bundled uniform blade on a coarser mesh, to keep the file fast
    return fb.load_case("uniform").with_(elements=8)


@pytest.fixture(scope="module")
def small_map(case):
    return fb.stability_map(case, mu=[0.0, 0.5, 1.1], kappa=[0.35, 0.5, 0.65], steps=STEPS,
                            progress=False)


@pytest.mark.filterwarnings("ignore::floquet_blade.errors.AccuracyWarning")
def test_every_map_point_equals_single_point_analysis(case, small_map):
    m = small_map
    assert m.shape == (3, 3) and not m.failed.any()
    for i, j in np.ndindex(m.shape):
        mu, kappa = m.axes["mu"][i], m.axes["kappa"][j]
        r = analyze(case, mu=mu, kappa=kappa, steps=STEPS)
        assert m.spectral_radius[i, j] == pytest.approx(r.spectral_radius, rel=1e-9)
        got = m.multipliers[i, j]
        assert np.sort_complex(got) == pytest.approx(np.sort_complex(r.multipliers), rel=1e-9,
                                                     abs=1e-12)
        k = int(np.argmax(r.exponents.real))
        assert m.max_real_exponent[i, j] == pytest.approx(r.exponents[k].real, rel=1e-9, abs=1e-12)
        assert m.frequency[i, j] == pytest.approx(abs(r.exponents[k].imag), rel=1e-8, abs=1e-10)
        # kind of the least-stable mode: the same revolution-averaged strain-energy share
        share = m.torsion_share[i, j]
        assert share == pytest.approx(r.kind_shares[k][1], rel=1e-6, abs=1e-9)
        if abs(share - 0.5) > 0.3:
            assert m.kind[i, j] == r.mode_kind[k]
        # frozen azimuth: max over psi of max Re of the frozen roots
        fz = float(np.max(r.frozen_roots.real))
        if abs(fz) > 1e-3:
            assert m.frozen_stable[i, j] == (fz < 0)


@pytest.mark.filterwarnings("ignore::floquet_blade.errors.AccuracyWarning")
def test_structural_axes_are_grouped_and_still_exact(case):
    m = fb.stability_map(case, x_theta=[0.0, 0.03], kappa=[0.4, 0.6], mu=[0.3], steps=STEPS,
                         progress=False, batch_size=3)
    for i, j in np.ndindex(2, 2):
        r = analyze(case.with_(x_theta=m.axes["x_theta"][i]), mu=0.3,
                    kappa=m.axes["kappa"][j], steps=STEPS)
        assert m.spectral_radius[i, j, 0] == pytest.approx(r.spectral_radius, rel=1e-9)


def test_dask_local_cluster_gives_the_same_blade_map(case, small_map):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        m = fb.stability_map(case, executor=client, mu=[0.0, 0.5, 1.1],
                             kappa=[0.35, 0.5, 0.65], steps=STEPS, progress=False, batch_size=2)
    assert m.equals(small_map)


def test_blade_map_round_trip_and_plot(case, small_map, tmp_path):
    back = MapResult.load(small_map.save(tmp_path / "m.nc"))
    assert back.equals(small_map)
    # the case is kept and rebuilt exactly (all but the file it was read from)
    assert back.case() == dataclasses.replace(case, source=None)
    fig = back.plot()
    assert fig.axes[0].get_xlabel() == "mu" and fig.axes[0].get_ylabel() == "kappa (chords)"


def test_houbolt_brooks_goes_unstable_near_its_critical_eccentricity(case):
    c = case.with_(mu=0.3, kappa=0.5)
    chk = fb.eccentricity_check(c, np.linspace(0.0, 0.2, 9), steps=512, progress=False)
    xc = chk.critical["FE"]
    assert set(chk.critical) >= {"2-mode", "FE"}
    assert xc == pytest.approx(fb.critical_eccentricity(c, None, None))
    x = chk.map.axes["x_theta"]
    hb, so = chk.map.stable[0], chk.map.stable[1]
    # stable below the critical value for both; Houbolt-Brooks loses it just past it,
    # the second-order formulation never does
    assert hb[x < 0.95 * xc].all() and not hb[x > 1.05 * xc].any()
    assert so.all()
    first = chk.first_unstable("houbolt-brooks")
    assert xc <= first <= xc + (x[1] - x[0])
    assert chk.first_unstable("second-order") is None
    fig = chk.plot()
    assert len(fig.axes[0].lines) >= 2 + len(chk.critical)


def test_map_command_writes_files_and_resumes(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["map", "uniform", "--mu", "0:1:3", "--kappa", "0.4,0.6", "--steps", "128",
            "--out", str(out), "--no-progress"]
    assert cli.main(argv) == 0
    files = sorted(p.name for p in out.iterdir())
    assert {"uniform-map.nc", "uniform-map.csv", "uniform-map.png", "checkpoints"} <= set(files)
    first = MapResult.load(out / "uniform-map.nc")
    assert first.shape == (3, 2) and first.inputs["options"]["steps"] == 128
    # the command runs on local processes by default: the same map as in this process
    ref = fb.stability_map(fb.load_case("uniform"), mu=[0.0, 0.5, 1.0], kappa=[0.4, 0.6],
                           steps=128, progress=False)
    for k in ("spectral_radius", "multipliers", "max_real_exponent", "frequency",
              "torsion_share", "frozen_max_real"):
        assert np.array_equal(getattr(first, k), getattr(ref, k), equal_nan=True), k
    assert len((out / "uniform-map.csv").read_text().splitlines()) == 1 + 6
    batches = sorted(out.glob("checkpoints/*/*.npz"))
    # --resume alone finishes the last sweep in --out: nothing is recomputed
    assert cli.main(["map", "--resume", "--out", str(out), "--no-progress"]) == 0
    assert sorted(out.glob("checkpoints/*/*.npz")) == batches
    again = MapResult.load(out / "uniform-map.nc")
    for k in ("spectral_radius", "multipliers", "kind", "frozen_max_real"):
        assert np.array_equal(getattr(again, k), getattr(first, k), equal_nan=False)
    capsys.readouterr()


@pytest.mark.parametrize("argv, option", [
    (["--mu", "0:1.2"], "--mu"),
    (["--kappa", "0.3:0.7:forty"], "--kappa"),
    (["--x_theta", "0:0.1:0"], "--x_theta"),
    (["--axis", "GJ"], "--axis"),
    (["--axis", "blade.GJ=1e5:2e5:-2"], "--axis blade.GJ"),
])
def test_map_command_rejects_malformed_grids(argv, option, tmp_path, capsys):
    rc = cli.main(["map", "uniform", *argv, "--out", str(tmp_path), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and f"{option} = " in err and "Traceback" not in err
    assert not (tmp_path / "checkpoints").exists()  # failed before any work


def test_map_command_names_an_unknown_parameter(tmp_path, capsys):
    rc = cli.main(["map", "uniform", "--axis", "warp=1,2", "--out", str(tmp_path),
                   "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "warp" in err and "not a case parameter" in err


@pytest.mark.filterwarnings("ignore::floquet_blade.errors.AccuracyWarning")
def test_default_map_accuracy_against_default_analysis(case):
    # maps default to rtol = MAP_RTOL = 1e-4 (step count refined per batch), analyze to
    # 1e-9: the spectral radii then agree to the map's tolerance (10 x rtol allows for
    # the estimate, which is of [Q] as a whole)
    kappa = [0.35, 0.5, 0.65]
    m = fb.stability_map(case, mu=[0.8], kappa=kappa, progress=False)
    from floquet_blade.maps.grid import MAP_RTOL
    assert m.inputs["options"]["rtol"] == MAP_RTOL == 1e-4
    for j, k in enumerate(kappa):
        r = analyze(case, mu=0.8, kappa=k)
        assert m.spectral_radius[0, j] == pytest.approx(r.spectral_radius, rel=10 * MAP_RTOL)


# ---------------------------------------------------------------------------------------
# map points against truths that do not go through the map machinery
# ---------------------------------------------------------------------------------------
def test_hover_row_equals_constant_coefficient_eigenvalues(case):
    # at mu = 0 A(psi) does not depend on psi, so [Q] = expm(2 pi A) exactly: the
    # multipliers are exp(2 pi s) with s the eigenvalues of A, and the frozen-azimuth
    # verdict is the Floquet verdict. Magnus steps are exact for constant A, so the
    # agreement is to round-off (1e-10 relative allows for the 10 x 10 eigenproblems).
    kappa = [0.35, 0.5, 0.65]
    m = fb.stability_map(case, mu=[0.0], kappa=kappa, progress=False)
    for j, k in enumerate(kappa):
        sysj = fb.build_system(case, mu=0.0, kappa=k)
        A0 = sysj(0.0)
        assert np.array_equal(A0, sysj(1.3))  # constant in hover
        s = np.linalg.eigvals(A0)
        top = s[np.argmax(s.real)]
        assert m.spectral_radius[0, j] == pytest.approx(np.exp(2 * np.pi * s.real.max()), rel=1e-10)
        assert m.max_real_exponent[0, j] == pytest.approx(top.real, rel=1e-10, abs=1e-12)
        assert m.frequency[0, j] == pytest.approx(abs(top.imag), rel=1e-10, abs=1e-12)
        assert m.frozen_max_real[0, j] == pytest.approx(s.real.max(), rel=1e-12, abs=1e-14)
        assert np.sort(np.abs(m.multipliers[0, j])) == pytest.approx(
            np.sort(np.exp(2 * np.pi * s.real)), rel=1e-10)
    assert np.array_equal(m.stable, m.frozen_stable)
    # both verdicts occur on this row, so the comparison is not vacuous
    assert m.stable.any() and not m.stable.all()


def test_rigid_flap_map_against_the_analytic_flap_equation():
    # docs/model.md section 4: the bundled rigid_flap case (e = 0, no reversed flow, no
    # non-circulatory terms) obeys beta'' + g/8 (1 + 4/3 mu sin psi) beta'
    # + (1 + g/8 (4/3 mu cos psi + mu^2 sin 2 psi)) beta = 0. Its [Q] is integrated here
    # directly with DOP853 (rtol 1e-12); the map at rtol = 1e-9 agrees to 1e-8 (the
    # finite-element blade with EI = 1e8 departs from a rigid one by about 1e-10).
    import math

    from scipy.integrate import solve_ivp

    from floquet_blade.aero.strip import lock_number

    rf = fb.load_case("rigid_flap")
    g = lock_number(rf)
    mus = [0.0, 0.4, 0.8, 1.2]
    m = fb.stability_map(rf, mu=mus, progress=False, rtol=1e-9)
    assert np.all(m.status == "ok")

    def A(psi, mu):
        c = g / 8 * (1 + 4 / 3 * mu * math.sin(psi))
        k = 1 + g / 8 * (4 / 3 * mu * math.cos(psi) + mu ** 2 * math.sin(2 * psi))
        return np.array([[0.0, 1.0], [-k, -c]])

    for i, mu in enumerate(mus):
        sol = solve_ivp(lambda t, y: (A(t, mu) @ y.reshape(2, 2)).ravel(), (0.0, 2 * np.pi),
                        np.eye(2).ravel(), method="DOP853", rtol=1e-12, atol=1e-14)
        want = np.linalg.eigvals(sol.y[:, -1].reshape(2, 2))
        got = m.multipliers[i]
        for lam in want:
            assert np.min(np.abs(got - lam)) < 1e-8 * abs(lam)
        assert m.spectral_radius[i] == pytest.approx(np.abs(want).max(), rel=1e-8)
        assert m.kind[i] == "bending"


def test_map_command_on_a_local_dask_cluster(tmp_path, capsys):
    # --dask without an address: the library starts (and closes) a LocalCluster of worker
    # processes; the map equals the in-process one bit for bit
    out = tmp_path / "dask"
    grid = ["--mu", "0:1:3", "--kappa", "0.4,0.6", "--steps", "128"]
    assert cli.main(["map", "uniform", *grid, "--dask", "--workers", "2", "--out", str(out),
                     "--no-progress"]) == 0
    got = MapResult.load(out / "uniform-map.nc")
    assert got.info["executor"] == "dask"
    ref = fb.stability_map(fb.load_case("uniform"), mu=np.linspace(0, 1, 3), kappa=[0.4, 0.6],
                           steps=128, progress=False)
    assert got.equals(ref)
    capsys.readouterr()


@pytest.mark.filterwarnings("ignore::floquet_blade.errors.AccuracyWarning")
def test_map_command_draws_the_eccentricity_check(case, tmp_path, monkeypatch, capsys):
    # `map CASE --x_theta ... --axis formulation=houbolt-brooks,second-order` (axes in this
    # order: x_theta first) draws the Houbolt-Brooks check with the structural critical values
    from floquet_blade.maps import eccentricity

    drawn = []
    plot = eccentricity.EccentricityCheck.plot

    def spy(self, *a, **kw):
        fig = plot(self, *a, **kw)
        drawn.append((self, [ln.get_label() for ln in fig.axes[0].lines]))
        return fig

    monkeypatch.setattr(eccentricity.EccentricityCheck, "plot", spy)
    out = tmp_path / "hb"
    argv = ["map", "uniform", "--x_theta", "0:0.2:9", "--axis",
            "formulation=houbolt-brooks,second-order", "--mu", "0.3", "--steps", "512",
            "--out", str(out), "--no-progress"]
    assert cli.main(argv) == 0
    assert (out / "uniform-map.png").exists()
    (chk, labels), = drawn
    assert chk.map.dims == ("x_theta", "formulation")  # the single-valued mu axis dropped
    xc = fb.critical_eccentricity(fb.load_case("uniform"), None, None)
    assert chk.critical["FE"] == pytest.approx(xc)
    assert any("finite elements" in lab for lab in labels)
    # x_theta first here (the other order: test_houbolt_brooks_goes_unstable_...)
    first = chk.first_unstable("houbolt-brooks")
    assert first is not None and xc <= first <= xc + 0.2 / 8
    assert chk.first_unstable("second-order") is None
    capsys.readouterr()


def test_map_command_takes_grid_specs_that_start_with_a_minus(tmp_path, capsys):
    out = tmp_path / "neg"
    argv = ["map", "uniform", "--x_theta", "-0.02:0.02:3", "--mu", "0.3", "--steps", "128",
            "--out", str(out), "--no-progress"]
    assert cli.main(argv) == 0
    m = MapResult.load(out / "uniform-map.nc")
    assert m.axes["x_theta"].tolist() == [-0.02, 0.0, 0.02]
    # a negative advance ratio is read as a value and then refused by the case, by name
    rc = cli.main(["map", "uniform", "--mu", "-1,0", "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "flight.mu = -1.0" in err and "Traceback" not in err


def test_map_command_hints_at_misspelt_options(capsys):
    # an unknown option exits 2 with the closest known one, or the --axis form for a case
    # parameter, instead of argparse's bare "unrecognized arguments"
    with pytest.raises(SystemExit) as e:
        cli.main(["map", "uniform", "--kapa", "0.3:0.5:3"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "--kapa (did you mean --kappa?)" in err and "0.3:0.5:3" not in err.splitlines()[-1]
    with pytest.raises(SystemExit):
        cli.main(["map", "uniform", "--GJ", "3e4:5e4:3"])
    assert "--axis GJ=SPEC" in capsys.readouterr().err
