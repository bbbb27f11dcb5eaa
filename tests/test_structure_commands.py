"""The ``floquet-blade modes`` and ``floquet-blade eccentricity`` commands."""

import matplotlib

matplotlib.use("Agg")

import numpy as np

from floquet_blade.cli import main
from floquet_blade.structure import critical_eccentricity


def test_modes_command_prints_table_and_writes_plots(tmp_path, capsys):
    assert main(["modes", "uniform", "--out", str(tmp_path), "--points", "3"]) == 0
    out = capsys.readouterr().out
    assert "B1" in out and "T1" in out and "rad/s" in out
    assert (tmp_path / "uniform-fan.png").stat().st_size > 0
    assert (tmp_path / "uniform-modes.png").stat().st_size > 0


def test_eccentricity_command(tmp_path, capsys):
    from floquet_blade.case.files import load_case

    assert main(["eccentricity", "uniform", "--modes", "1", "--table", "0:0.1:3",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    x2 = critical_eccentricity(load_case("uniform"))
    assert f"{x2:.4f}" in out and "finite-element model" in out and "second-order" in out
    assert (tmp_path / "uniform-x_theta.png").exists()


def test_bad_options_exit_2_with_one_line(capsys):
    assert main(["eccentricity", "uniform", "--modes", "0"]) == 2
    err = capsys.readouterr().err
    assert "--modes" in err and "Traceback" not in err
    assert main(["modes", "uniform", "--omega-max", "-3"]) == 2
    assert "--omega-max" in capsys.readouterr().err


def test_a_non_rotating_lag_case_file(tmp_path, capsys):
    """omega = 0 is allowed in a file (a structural case): modes print lag modes with
    per rev 'nan', the fan plot needs --omega-max, the aeroelastic analyses refuse it
    naming rotor.omega."""
    import pytest

    import floquet_blade as fb
    from floquet_blade.errors import CaseError

    p = tmp_path / "still.toml"
    p.write_text('name = "still"\n[rotor]\nradius = 6.0\nhinge_offset = 0.0\nomega = 0.0\n'
                 'root = "cantilever"\n[blade]\nmass = 8.0\nEI = 2e5\nEI_lag = 8e5\nGJ = 5e4\n'
                 'I_theta = 0.1\nchord = 0.4\n[aero]\nrho = 1.225\nlift_slope = 5.73\nkappa = 0.5\n'
                 '[model]\nelements = 10\nlag_modes = 2\n')
    case = fb.load_case(p)
    res = fb.modes(case)
    assert res.kinds.count("lag") == 2 and np.all(np.isnan(res.per_rev))
    # non-rotating uniform cantilever: lag / flap = sqrt(EI_lag / EI) = 2, mode by mode
    flap = res.frequencies[[k == "bending" for k in res.kinds]]
    lag = res.frequencies[[k == "lag" for k in res.kinds]]
    from rounding import eig_rtol

    M, _, K = res.fem.matrices(omega=0.0)
    tol = eig_rtol(K, M, flap[0] ** 2)[0]                    # rounding of the lowest root
    np.testing.assert_allclose(lag / flap[:2], 2.0, rtol=tol)
    assert main(["modes", str(p), "--out", str(tmp_path)]) == 2
    assert "--omega-max" in capsys.readouterr().err
    assert main(["modes", str(p), "--out", str(tmp_path), "--omega-max", "30",
                 "--points", "3"]) == 0
    out = capsys.readouterr().out
    assert "L1" in out and "lag share" in out
    assert main(["modes", str(p), "--no-plot", "--lag", "1", "--bending", "1", "--torsion", "0"]) == 0
    out = capsys.readouterr().out
    assert "L1" in out and "L2" not in out and "B2" not in out
    with pytest.raises(CaseError, match=r"^rotor\.omega = 0\.0 .*rotating blade"):
        fb.analyze(case.with_(lag_modes=0))


def test_a_structural_case_needs_no_aero_table(tmp_path, capsys):
    """A file without [aero] is a structural case: modes, the fan plot, generalized
    coordinates, save and load work; the aeroelastic analyses refuse it naming [aero]."""
    import dataclasses

    import pytest

    import floquet_blade as fb
    from floquet_blade.errors import CaseError

    p = tmp_path / "bare.toml"
    p.write_text('name = "bare"\n[rotor]\nradius = 6.0\nhinge_offset = 0.2\nomega = 25.0\n'
                 '[blade]\nmass = 8.0\nEI = 2e5\nGJ = 5e4\nI_theta = 0.1\nchord = 0.4\n')
    case = fb.load_case(p)
    assert case.aero is None
    assert fb.modes(case).kinds == ("bending", "bending", "torsion")
    assert fb.generalized(case).labels == ("B1", "B2", "T1")
    back = fb.load_case(fb.save_case(case, tmp_path / "again.toml"))
    assert dataclasses.replace(back, source=None) == dataclasses.replace(case, source=None)
    assert main(["modes", str(p), "--no-plot"]) == 0 and "B1" in capsys.readouterr().out
    with pytest.raises(CaseError, match=r"^aero is invalid: .*no \[aero\] table"):
        fb.analyze(case)
    with pytest.raises(CaseError, match=r"no \[aero\] table; changing kappa"):
        case.with_(kappa=0.4)
