"""The ``floquet-blade floquet`` and ``floquet-blade frozen`` sub-commands."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade.cli import main

CASES = Path(__file__).resolve().parents[1] / "cases"


def test_floquet_command_prints_table_and_writes_plot(tmp_path, capsys):
    rc = main(["floquet", "rigid_flap", "--mu", "0.5", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0
    assert "mu = 0.5" in out and "bending" in out and "spectral radius" in out
    assert (tmp_path / "rigid_flap-floquet-mu0.5-kappa0.5.png").is_file()
    # the printed spectral radius is the library's
    res = fb.analyze(fb.load_case("rigid_flap"), mu=0.5)
    assert f"spectral radius {res.spectral_radius:.6g}" in out


def test_frozen_command_two_mode_case(tmp_path, capsys):
    text = (CASES / "uniform.toml").read_text().replace("bending_modes = 2", "bending_modes = 1")
    path = tmp_path / "two.toml"
    path.write_text(text)
    rc = main(["frozen", str(path), "--mu", "0.3", "--every", "90", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0
    assert "psi =  270.0 deg" in out and "coupling ratio eta" in out
    assert len(list(tmp_path.glob("*.png"))) == 2


@pytest.mark.parametrize("argv,key", [
    (["floquet", "rigid_flap", "--mu", "-0.1"], "flight.mu"),
    (["floquet", "uniform", "--kappa", "0.9", "--no-plot"], "aero.kappa"),
    (["frozen", "uniform", "--points", "1"], "--points"),
])
def test_bad_options_exit_2_naming_the_key(argv, key, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert key in err and "Traceback" not in err
