"""TOML case files: load_case / save_case, their errors, the bundled cases."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import pytest

import floquet_blade as fb
from floquet_blade.case import files as fbc
from floquet_blade.case.data import Aero, BladeProperties, Case, Flight, ModelSettings, Rotor
from floquet_blade.errors import CaseError, InputError

REPO = Path(__file__).resolve().parent.parent

MINIMAL = """\
name = "minimal"

[rotor]
radius = 8.0
hinge_offset = 0.3
omega = 23.0

[blade]
mass = 9.0
EI = 1.0e5
GJ = 5.0e4
I_theta = 0.2
chord = 0.4

[aero]
rho = 1.225
lift_slope = 5.73
kappa = 0.5
"""


def write(tmp_path: Path, text: str, name: str = "case.toml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def replace_line(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def expect_error(path: Path, field: str, *fragments: str) -> CaseError:
    """load_case(path) raises a CaseError on ``field`` whose message names key and file."""
    with pytest.raises(CaseError) as info:
        fb.load_case(path)
    err = info.value
    msg = str(err)
    assert err.field == field, msg
    assert field in msg, msg
    assert err.source == str(path), msg
    assert str(path) in msg, msg
    for f in fragments:
        assert f in msg, (f, msg)
    return err


# ---------------------------------------------------------------------------------------
# reading a valid file
# ---------------------------------------------------------------------------------------
def test_minimal_file_gives_dataclass_defaults(tmp_path):
    p = write(tmp_path, MINIMAL)
    case = fb.load_case(p)
    expected = Case(
        name="minimal",
        rotor=Rotor(radius=8.0, hinge_offset=0.3, omega=23.0),
        blade=BladeProperties(mass=9.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4),
        aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5),
        source=str(p),
    )
    assert case == expected
    assert case.flight == Flight() and case.model == ModelSettings()
    assert case.calibrated is False and case.notes == ""
    assert case.source == str(p)


def test_pathlike_and_str_paths_agree(tmp_path):
    p = write(tmp_path, MINIMAL)
    assert fb.load_case(p) == fb.load_case(str(p))


def test_integers_accepted_for_real_numbers(tmp_path):
    p = write(tmp_path, replace_line(MINIMAL, "radius = 8.0", "radius = 8"))
    case = fb.load_case(p)
    assert case.rotor.radius == 8.0 and isinstance(case.rotor.radius, float)


def test_arrays_over_r_become_tuples(tmp_path):
    text = replace_line(MINIMAL, "mass = 9.0", "r = [0.3, 4.0, 8.0]\nmass = [10.0, 9.0, 8]")
    case = fb.load_case(write(tmp_path, text))
    assert case.blade.r == (0.3, 4.0, 8.0)
    assert case.blade.mass == (10.0, 9.0, 8.0)
    assert all(isinstance(v, float) for v in case.blade.mass)
    # linear between stations (an exact identity of the data model)
    assert float(case.blade.at("mass", 2.15)) == pytest.approx(9.5)


def test_x_ea_instead_of_kappa(tmp_path):
    case = fb.load_case(write(tmp_path, replace_line(MINIMAL, "kappa = 0.5", "x_ea = 0.35")))
    assert case.aero.kappa is None
    assert case.x_ea == 0.35
    assert case.kappa == pytest.approx(0.75 - 0.35, abs=1e-15)  # kappa = x_cp_rev - x_ea


def test_units_si_accepted(tmp_path):
    case = fb.load_case(write(tmp_path, 'units = "SI"\n' + MINIMAL))
    assert case.name == "minimal"


def test_all_optional_keys(tmp_path):
    text = (
        'name = "full"\nunits = "SI"\ncalibrated = true\nnotes = "n"\n'
        "[rotor]\nradius = 8.0\nhinge_offset = 0.0\nomega = 20.0\nroot = \"cantilever\"\n"
        "flap_spring = 1.0\nflap_damper = 2.0\npitch_spring = 3.0\ntip_mass = 4.0\nblades = 3\n"
        "lag_hinge_offset = 0.0\nlag_spring = 5.0\ntip_inertia = 0.5\n"
        "[blade]\nmass = 9.0\nEI = 1e5\nGJ = 5e4\nI_theta = 0.2\nchord = 0.4\nx_theta = -0.01\n"
        "root_cutout = 1.0\nm_b = 90.0\nS_b = 280.0\nI_b = 1000.0\n"
        "EI_lag = 3e5\ntwist = -0.1\nI_flap = 0.01\n"
        "point_mass_r = [2.0, 8.0]\npoint_mass = [1.5, 0.5]\nEI_GJ = 1e4\n"
        "[rotor.lag_damper]\nmodel = \"hydraulic\"\nc = 4000.0\nk = 1.0e4\n"
        "[hub]\nm_x = 8000.0\nm_y = 3000.0\nk_x = 1e6\nk_y = 2e6\nc_x = 5e4\nc_y = 2e4\n"
        "height = 1.5\nI_roll = 1e4\nk_roll = 1e6\nc_roll = 1e3\nI_pitch = 3e4\n"
        "k_pitch = 2e6\nc_pitch = 2e3\n"
        "[aero]\nrho = 1.0\nlift_slope = 6.0\nx_ea = 0.3\nreversed_flow = false\n"
        "noncirculatory = false\nf_am = true\nf_nv = false\ntip_loss = 0.97\nx_ac = 0.24\n"
        "x_cp_rev = 0.76\nc_d0 = 0.01\n"
        "[flight]\nmu = 0.4\ntheta_0 = 0.1\ntheta_1c = 0.01\ntheta_1s = -0.02\nC_T = 0.006\n"
        "[model]\nformulation = \"second-order\"\nelements = 8\nbending_modes = 3\n"
        "torsion_modes = 2\nbasis = \"coupled\"\ndamping_ratio = 0.01\ngauss_points = 5\n"
        "blade = \"elastic\"\n"
        "lag_modes = 1\n"
    )
    case = fb.load_case(write(tmp_path, text))
    assert case.calibrated is True
    assert case.rotor.pitch_spring == 3.0 and case.rotor.root == "cantilever"
    assert case.blade.x_theta == -0.01
    assert case.aero.reversed_flow is False and case.aero.tip_loss == 0.97
    assert case.aero.apparent_mass is True and case.aero.noncirculatory_velocity is False
    assert (case.x_ea, case.x_ac, case.x_cp_rev) == (0.3, 0.24, 0.76)
    assert case.model == ModelSettings("second-order", 8, 3, 2, "coupled", 0.01, 5, blade="elastic",
                                       lag_modes=1)
    assert (case.rotor.lag_spring, case.blade.EI_lag, case.blade.twist, case.blade.I_flap) == \
        (5.0, 3e5, -0.1, 0.01)
    assert case.blade.point_mass_r == (2.0, 8.0) and case.rotor.tip_inertia == 0.5
    # every field of every table was given, so the file exercised the whole schema (the
    # elastic axis has one source: aero.x_ea here; blade.x_ea in tests/test_spanwise_ea.py;
    # kappa is not given with x_ac / x_cp_rev, which it would set)
    for table, cls in fbc.TABLES.items():
        names = {f.name for f in dataclasses.fields(cls)}
        skip = {"kappa", "r"} | ({"x_ea"} if table == "blade" else set())
        skip |= {"inflow"} if table == "flight" else set()  # exclusive with C_T (given here)
        assert names - skip <= set(fbc.case_to_dict(case)[table]), table


# ---------------------------------------------------------------------------------------
# round trip
# ---------------------------------------------------------------------------------------
def _round_trip(case: Case, tmp_path: Path) -> Case:
    p = fb.save_case(case, tmp_path / "out.toml")
    assert p == tmp_path / "out.toml"
    back = fb.load_case(p)
    assert back.source == str(p)
    return dataclasses.replace(back, source=case.source)


def test_round_trip_exact_uniform(tmp_path):
    case = fb.load_case("uniform")
    assert _round_trip(case, tmp_path) == case


def test_round_trip_exact_awkward_values(tmp_path):
    # values whose decimal forms are long: exact float round trip (repr), tables,
    # x_ea instead of kappa, a pitch spring, a multi-line note with quotes and backslash
    case = Case(
        name="awkward \"name\"",
        rotor=Rotor(radius=7.0 + 1 / 3, hinge_offset=0.1 + 0.2, omega=math.pi * 7,
                    pitch_spring=1.0 / 7.0, blades=5, root="cantilever"),
        blade=BladeProperties(mass=(10.1, 9.0 + 1e-13, 8.0), EI=(1e5, 2e5 / 3, 3e4),
                              GJ=5e4, I_theta=0.2, chord=0.4, x_theta=(0.0, -1e-3, 2.5e-2),
                              r=(0.0, 3.0, 7.0 + 1 / 3)),
        aero=Aero(rho=1.225, lift_slope=2 * math.pi, x_ea=0.3, reversed_flow=False),
        flight=Flight(mu=0.35),
        model=ModelSettings(formulation="second-order", elements=7, bending_modes=0,
                            torsion_modes=2, damping_ratio=1e-3),
        calibrated=True,
        notes='line 1\nline "2" with \\ backslash\n  indented\n',
    )
    back = _round_trip(case, tmp_path)
    assert back == case
    assert back.blade.EI[1] == 2e5 / 3  # bit-exact, not approximately


def test_round_trip_with_(tmp_path):
    case = fb.load_case("uniform").with_(x_theta=0.031, mu=0.42, kappa=0.4, elements=12)
    assert _round_trip(case, tmp_path) == case


def test_save_case_rejects_non_case(tmp_path):
    with pytest.raises(CaseError, match="case"):
        fb.save_case({"name": "x"}, tmp_path / "x.toml")


def test_save_case_unwritable(tmp_path):
    with pytest.raises(CaseError) as info:
        fb.save_case(fb.load_case("uniform"), tmp_path / "no" / "such" / "dir.toml")
    assert info.value.field == "file"


def test_case_dict_round_trip():
    case = fb.load_case("uniform")
    back = fbc.case_from_dict(fbc.case_to_dict(case), source=case.source)
    assert back == case


# ---------------------------------------------------------------------------------------
# errors: every one names the dotted key and the file
# ---------------------------------------------------------------------------------------
def test_error_is_input_error_and_value_error(tmp_path):
    p = write(tmp_path, replace_line(MINIMAL, "radius = 8.0", "radius = -8.0"))
    with pytest.raises(ValueError):
        fb.load_case(p)
    with pytest.raises(InputError):
        fb.load_case(p)


def test_file_not_found(tmp_path):
    p = tmp_path / "nope.toml"
    err = expect_error(p, "file", "not found")
    assert err.value == str(p)


def test_directory_instead_of_file(tmp_path):
    expect_error(tmp_path, "file", "directory")


def test_unknown_bundled_name_suggests():
    with pytest.raises(CaseError) as info:
        fb.load_case("unifrom")
    msg = str(info.value)
    assert info.value.field == "file" and "unifrom" in msg
    assert "did you mean 'uniform'" in msg
    assert "rigid_flap" in msg  # lists what is bundled


@pytest.mark.parametrize("bad, line", [("radius = = 8.0", 4), ("[rotor", 3)])
def test_toml_syntax_error_with_line(tmp_path, bad, line):
    old = "radius = 8.0" if bad.startswith("radius") else "[rotor]"
    p = write(tmp_path, replace_line(MINIMAL, old, bad))
    err = expect_error(p, "toml", f"line {line}", "valid TOML")
    assert bad in str(err)  # the offending line is quoted


def test_not_utf8(tmp_path):
    p = tmp_path / "latin1.toml"
    p.write_bytes(MINIMAL.replace('"minimal"', '"caf\xe9"').encode("latin-1"))
    expect_error(p, "file", "UTF-8", "line 1")


@pytest.mark.parametrize(
    "key, old",
    [
        ("name", 'name = "minimal"'),
        ("rotor.radius", "radius = 8.0"),
        ("rotor.hinge_offset", "hinge_offset = 0.3"),
        ("rotor.omega", "omega = 23.0"),
        ("blade.mass", "mass = 9.0"),
        ("blade.EI", "EI = 1.0e5"),
        ("blade.GJ", "GJ = 5.0e4"),
        ("blade.I_theta", "I_theta = 0.2"),
        ("blade.chord", "chord = 0.4"),
        ("aero.rho", "rho = 1.225"),
        ("aero.lift_slope", "lift_slope = 5.73"),
    ],
)
def test_missing_required_key(tmp_path, key, old):
    p = write(tmp_path, replace_line(MINIMAL, old + "\n", ""))
    expect_error(p, key, "missing")


def test_a_file_written_by_0_1_loads_where_it_means_the_same(tmp_path):
    """Version 0.1 wrote x_ac = 0.25 and x_cp_rev = 0.75 beside kappa. At kappa = 0.5 that
    is what kappa sets now: the file loads and the centres come from kappa. At another
    kappa the file meant x_ea = 0.75 - kappa: refused, naming the equivalent case."""
    old = replace_line(MINIMAL, "kappa = 0.5", "kappa = 0.5\nx_ac = 0.25\nx_cp_rev = 0.75")
    case = fb.load_case(write(tmp_path, old))
    assert case.aero.x_ac is None and case.aero.x_cp_rev is None
    assert case == fb.load_case(write(tmp_path, MINIMAL)).with_(source=case.source)
    with pytest.raises(CaseError) as err:
        fb.load_case(write(tmp_path, old.replace("kappa = 0.5", "kappa = 0.4")))
    assert err.value.field == "aero.x_ac" and "x_ea = 0.35 and no kappa" in str(err.value)


def test_kappa_and_x_ea_are_optional(tmp_path):
    """Without them: the elastic axis at the quarter chord, the geometric centres."""
    case = fb.load_case(write(tmp_path, replace_line(MINIMAL, "kappa = 0.5\n", "")))
    assert case.aero.kappa is None and case.aero.x_ea is None
    assert (case.x_ea, case.x_ac, case.x_cp_rev, case.kappa) == (0.25, 0.25, 0.75, 0.5)


@pytest.mark.parametrize("table", ["rotor", "blade"])
def test_missing_required_table(tmp_path, table):
    """[rotor] and [blade] are required; without [aero] the case is a structural one
    (tests/test_structure_commands.py)."""
    text = MINIMAL
    start = text.index(f"[{table}]")
    end = text.find("\n[", start + 1)
    text = text[:start] + (text[end + 1:] if end >= 0 else "")
    first = next(k for k, s in fbc._SCHEMA[table].items() if s.required)
    expect_error(write(tmp_path, text), f"{table}.{first}", f"no [{table}] table")


@pytest.mark.parametrize(
    "old, new, field, suggestion",
    [
        ("radius = 8.0", "radius = 8.0\nradios = 8.0", "rotor.radios", "rotor.radius"),
        ("EI = 1.0e5", "EI = 1.0e5\nei = 2.0", "blade.ei", "blade.EI"),
        ("chord = 0.4", "chord = 0.4\nI_tehta = 0.3", "blade.I_tehta", "blade.I_theta"),
        ("kappa = 0.5", "kappa = 0.5\nkapa = 0.4", "aero.kapa", "aero.kappa"),
        ("kappa = 0.5", "kappa = 0.5\nmu = 0.3", "aero.mu", "[flight]"),
        ('name = "minimal"', 'name = "minimal"\nnmae = "x"', "nmae", "'name'"),
        ('name = "minimal"', 'name = "minimal"\nmu = 0.3', "mu", "[flight]"),
    ],
)
def test_unknown_key_suggests_closest(tmp_path, old, new, field, suggestion):
    p = write(tmp_path, replace_line(MINIMAL, old, new))
    err = expect_error(p, field, "unknown", suggestion)
    # the line of the offending key is named
    lineno = p.read_text().splitlines().index(new.splitlines()[-1]) + 1
    assert f"line {lineno}" in str(err)


def test_unknown_table_suggests_closest(tmp_path):
    p = write(tmp_path, MINIMAL + "\n[flihgt]\nmu = 0.3\n")
    expect_error(p, "flihgt", "unknown table", "[flight]")


def test_subtable_inside_table_is_unknown_key(tmp_path):
    p = write(tmp_path, MINIMAL + "\n[aero.extra]\nx = 1\n")
    expect_error(p, "aero.extra", "unknown key in [aero]")


def test_source_key_not_allowed(tmp_path):
    expect_error(write(tmp_path, 'source = "x"\n' + MINIMAL), "source", "path")


@pytest.mark.parametrize("units", ['"imperial"', '"ft-lb"', "1"])
def test_units_other_than_si(tmp_path, units):
    expect_error(write(tmp_path, f"units = {units}\n" + MINIMAL), "units", "SI")


@pytest.mark.parametrize(
    "old, new, field, fragment",
    [
        ("radius = 8.0", 'radius = "8.0"', "rotor.radius", "a number (m), got a string"),
        ("omega = 23.0", "omega = true", "rotor.omega", "got a boolean"),
        ("omega = 23.0", "omega = [23.0, 24.0]", "rotor.omega", "got an array"),
        ("chord = 0.4", 'chord = "wide"', "blade.chord", "a number or an array"),
        ("chord = 0.4", "chord = {a = 1}", "blade.chord", "got a table"),
        ("kappa = 0.5", 'kappa = "0.5"', "aero.kappa", "remove the quotes"),
        ("rho = 1.225", "rho = 1979-05-27", "aero.rho", "got a date"),
        ('name = "minimal"', "name = 3", "name", "a string"),
    ],
)
def test_wrong_type(tmp_path, old, new, field, fragment):
    expect_error(write(tmp_path, replace_line(MINIMAL, old, new)), field, fragment)


def test_array_for_advance_ratio(tmp_path):
    p = write(tmp_path, MINIMAL + "\n[flight]\nmu = [0.1, 0.2]\n")
    expect_error(p, "flight.mu", "a number, got an array")


@pytest.mark.parametrize(
    "extra, field, fragment",
    [
        ("elements = 20.0", "model.elements", "integer"),
        ('elements = "20"', "model.elements", "integer"),
        ("bending_modes = true", "model.bending_modes", "integer"),
        ('formulation = "houbolt"', "model.formulation", "did you mean 'houbolt-brooks'"),
        ('basis = "modal"', "model.basis", "'uncoupled', 'coupled'"),
        ("damping_ratio = -0.1", "model.damping_ratio", ">= 0"),
        ("elements = 0", "model.elements", ">= 1"),
        ("gauss_points = -2", "model.gauss_points", ">= 1"),
    ],
)
def test_model_table_errors(tmp_path, extra, field, fragment):
    expect_error(write(tmp_path, MINIMAL + f"\n[model]\n{extra}\n"), field, fragment)


def test_both_modes_zero(tmp_path):
    p = write(tmp_path, MINIMAL + "\n[model]\nbending_modes = 0\ntorsion_modes = 0\n")
    err = expect_error(p, "model.bending_modes", "cannot all be 0")
    assert err.__cause__ is not None  # re-raised from the dataclass' own CaseError


def test_wrong_type_in_array_names_index(tmp_path):
    text = replace_line(MINIMAL, "mass = 9.0", 'r = [0.3, 4.0, 8.0]\nmass = [10.0, "9", 8.0]')
    expect_error(write(tmp_path, text), "blade.mass[1]", "a number (kg/m), got a string")


def test_array_of_wrong_length(tmp_path):
    text = replace_line(MINIMAL, "mass = 9.0", "r = [0.3, 4.0, 8.0]\nmass = [10.0, 9.0]")
    expect_error(write(tmp_path, text), "blade.mass", "one value per station (3)")


def test_array_without_stations(tmp_path):
    text = replace_line(MINIMAL, "mass = 9.0", "mass = [10.0, 9.0]")
    expect_error(write(tmp_path, text), "blade.mass", "blade.r")


def test_stations_not_increasing(tmp_path):
    text = replace_line(MINIMAL, "mass = 9.0", "r = [0.3, 5.0, 4.0, 8.0]\nmass = 9.0")
    p = write(tmp_path, text)
    err = expect_error(p, "blade.r", "strictly increasing", "line 9")
    assert err.value == [0.3, 5.0, 4.0, 8.0]


def test_stations_not_covering_blade(tmp_path):
    text = replace_line(MINIMAL, "mass = 9.0", "r = [0.3, 4.0, 7.5]\nmass = 9.0")
    expect_error(write(tmp_path, text), "blade.r", "rotor.radius = 8.0")


def test_hinge_offset_at_or_beyond_radius(tmp_path):
    for e in ("8.0", "9.5"):
        text = replace_line(MINIMAL, "hinge_offset = 0.3", f"hinge_offset = {e}")
        expect_error(write(tmp_path, text), "rotor.hinge_offset", "< rotor.radius = 8.0",
                     "line 5")


@pytest.mark.parametrize(
    "old, new, field, fragment",
    [
        ("radius = 8.0", "radius = -8.0", "rotor.radius", "> 0"),
        ("hinge_offset = 0.3", "hinge_offset = -0.3", "rotor.hinge_offset", ">= 0"),
        ("omega = 23.0", "omega = -1.0", "rotor.omega", ">= 0"),
        ("mass = 9.0", "mass = -9.0", "blade.mass", "> 0"),
        ("EI = 1.0e5", "EI = 0", "blade.EI", "> 0"),
        ("GJ = 5.0e4", "GJ = -1.0", "blade.GJ", "> 0"),
        ("I_theta = 0.2", "I_theta = -0.2", "blade.I_theta", "> 0"),
        ("chord = 0.4", "chord = nan", "blade.chord", "finite"),
        ("rho = 1.225", "rho = inf", "aero.rho", "finite"),
        ("lift_slope = 5.73", "lift_slope = -5.73", "aero.lift_slope", "> 0"),
        ("kappa = 0.5", "kappa = 0.9", "aero.kappa", "allowed kappa in [-0.25, 0.75]"),
        ("kappa = 0.5", "kappa = 0.5\nx_ea = 0.7", "aero.kappa", "allowed kappa in [0.2, 0.3]"),
        ("kappa = 0.5", "kappa = 0.5\nx_ea = 0.8", "aero.kappa", "aft of 0.75 chord"),
        ("kappa = 0.5", "x_ea = 1.2", "aero.x_ea", "[0, 1]"),
        ("kappa = 0.5", "kappa = 0.5\nx_ac = 0.3", "aero.x_ac", "which sets x_ac = 0.25"),
        ("kappa = 0.5", "kappa = 0.4\nx_ac = 0.25\nx_cp_rev = 0.75", "aero.x_ac",
         "floquet_blade 0.1"),
        ("kappa = 0.5", "x_cp_rev = 1.25", "aero.x_cp_rev", "[0, 1]"),
        ("kappa = 0.5", "f_am = 1", "aero.f_am", "true or false"),
        ("kappa = 0.5", "kappa = 0.5\ntip_loss = 1.2", "aero.tip_loss", "(0, 1]"),
        ("radius = 8.0", 'radius = 8.0\nroot = "free"', "rotor.root", "'hinged', 'cantilever'"),
        ("radius = 8.0", "radius = 8.0\nblades = 0", "rotor.blades", "positive integer"),
        ("radius = 8.0", "radius = 8.0\npitch_spring = 0.0", "rotor.pitch_spring", "> 0"),
        ("chord = 0.4", "chord = 0.4\nroot_cutout = 9.0", "blade.root_cutout", "< rotor.radius"),
        ('name = "minimal"', 'name = ""', "name", "non-empty"),
        ('name = "minimal"', 'name = "m"\ncalibrated = "yes"', "calibrated", "true or false"),
        ('name = "minimal"', 'name = "m"\nnotes = 1', "notes", "a string"),
    ],
)
def test_invalid_values(tmp_path, old, new, field, fragment):
    expect_error(write(tmp_path, replace_line(MINIMAL, old, new)), field, fragment)


def test_negative_in_array_names_index(tmp_path):
    text = replace_line(MINIMAL, "EI = 1.0e5", "r = [0.3, 8.0]\nEI = [1.0e5, -1.0]")
    expect_error(write(tmp_path, text), "blade.EI[1]", "> 0")


def test_table_given_as_value(tmp_path):
    expect_error(write(tmp_path, MINIMAL + "flight = 0.3\n"), "aero.flight", "unknown key in [aero]")
    text = 'name = "x"\nflight = 0.3\n' + MINIMAL.split("\n", 1)[1]
    expect_error(write(tmp_path, text), "flight", "a table [flight]")


def test_case_from_dict_errors_without_file():
    with pytest.raises(CaseError) as info:
        fbc.case_from_dict({"name": "x"})
    assert info.value.field == "rotor.radius" and info.value.source is None
    with pytest.raises(CaseError):
        fbc.case_from_dict(["not", "a", "dict"])


# ---------------------------------------------------------------------------------------
# bundled cases
# ---------------------------------------------------------------------------------------
def test_bundled_name_lookup_finds_repo_cases():
    case = fb.load_case("uniform")
    assert Path(case.source).name == "uniform.toml"
    assert Path(case.source).parent.name in ("data", "cases")
    assert case == fb.load_case(case.source)


def test_bundled_lookup_prefers_package_data(tmp_path, monkeypatch):
    data, repo = tmp_path / "data", tmp_path / "cases"
    data.mkdir(), repo.mkdir()
    (repo / "only_repo.toml").write_text(MINIMAL.replace('"minimal"', '"repo"'))
    (repo / "both.toml").write_text(MINIMAL.replace('"minimal"', '"repo copy"'))
    (data / "both.toml").write_text(MINIMAL.replace('"minimal"', '"package copy"'))
    monkeypatch.setattr(fbc, "_PACKAGE_DATA", data)
    monkeypatch.setattr(fbc, "_REPO_CASES", repo)
    assert fb.load_case("both").name == "package copy"
    assert fb.load_case("only_repo").name == "repo"
    assert fbc.bundled_cases() == ["both", "only_repo"]


def test_bundled_name_does_not_shadow_a_local_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("uniform").write_text(MINIMAL)  # a file literally called "uniform" wins
    assert fb.load_case("uniform").name == "minimal"


def test_package_data_copies_match_repo_cases():
    data = REPO / "floquet_blade" / "data"
    if not data.is_dir():
        pytest.skip("floquet_blade/data/ not populated in this checkout")
    for p in data.glob("*.toml"):
        repo_copy = REPO / "cases" / p.name
        if repo_copy.is_file():
            assert p.read_bytes() == repo_copy.read_bytes(), f"{p} differs from {repo_copy}"


@pytest.mark.parametrize("path", sorted((REPO / "cases").glob("*.toml")), ids=lambda p: p.stem)
def test_every_bundled_file_loads_and_round_trips(path, tmp_path):
    case = fb.load_case(path)
    assert case.name == path.stem
    assert _round_trip(case, tmp_path) == case


def _lock_number(case: Case) -> float:
    """gamma = rho a c R^4 / I_b, I_b = int_e^R m (r - e)^2 dr (uniform m)."""
    ro, b, a = case.rotor, case.blade, case.aero
    i_b = b.mass * (ro.radius - ro.hinge_offset) ** 3 / 3.0
    return a.rho * a.lift_slope * b.chord * ro.radius ** 4 / i_b


def test_uniform_case_is_ch34_sized():
    case = fb.load_case("uniform")
    ro, b = case.rotor, case.blade
    assert (ro.radius, ro.hinge_offset, ro.omega) == (8.534, 0.3048, 23.1)
    assert (b.chord, b.mass, case.aero.rho, case.aero.lift_slope) == (0.4167, 9.23, 1.225, 5.73)
    assert case.kappa == 0.5 and case.x_ea == 0.25 and case.mu == 0.3
    assert b.uniform and ro.root == "hinged"
    # Flap inertia about the hinge: NASA TN D-4632 gives 1264 slug ft^2 = 1714 kg m^2 for
    # the H-34 blade (reference README section 1); the uniform 9.23 kg/m was fitted to it.
    assert b.mass * (ro.radius - ro.hinge_offset) ** 3 / 3 == pytest.approx(1714, rel=0.01)
    # Lock number "about 9.3" (Prouty, reference README section 1): within 5 %.
    assert _lock_number(case) == pytest.approx(9.3, rel=0.05)
    # First uniform clamped-free torsion frequency, omega^2 = (pi / 2L)^2 GJ / I_theta
    # + Omega^2 (propeller moment, docs/model.md section 2), near CR-2379 Table 2's 173.6 rad/s.
    length = ro.radius - ro.hinge_offset
    w_t = math.sqrt((math.pi / (2 * length)) ** 2 * b.GJ / b.I_theta + ro.omega ** 2)
    assert w_t == pytest.approx(173.6, rel=0.01)


def test_rigid_flap_case_is_the_model_md_limit():
    case = fb.load_case("rigid_flap")
    assert case.rotor.hinge_offset == 0.0 and case.rotor.root == "hinged"
    assert case.rotor.flap_spring == 0.0 and case.rotor.flap_damper == 0.0
    assert case.model.bending_modes == 1 and case.model.torsion_modes == 0
    assert case.aero.reversed_flow is False and case.aero.noncirculatory is False
    assert case.aero.tip_loss == 1.0 and case.blade.root_cutout == 0.0
    assert case.blade.x_theta == 0.0 and case.blade.uniform
    assert case.model.damping_ratio == 0.0
    # "very stiff": the first elastic flap frequency of a hinged-free uniform beam,
    # (beta L)^2 sqrt(EI / m L^4) with beta L = 3.9266, is far above the 1/rev rigid mode.
    ro, b = case.rotor, case.blade
    w_elastic = 3.9266 ** 2 * math.sqrt(b.EI / (b.mass * ro.radius ** 4))
    assert w_elastic > 20 * ro.omega
    # gamma = 3 rho a c R / m for a uniform blade hinged on the axis (stated in the file)
    assert _lock_number(case) == pytest.approx(8.11, abs=0.005)


# ---------------------------------------------------------------------------------------
# with_ on a loaded case, docs coverage
# ---------------------------------------------------------------------------------------
def test_with_on_loaded_case():
    case = fb.load_case("uniform")
    new = case.with_(x_theta=0.05, mu=0.2, **{"aero.x_ea": 0.3})
    assert new.blade.x_theta == 0.05 and new.mu == 0.2
    # kappa (the moment arms) stays: the centres move with the elastic axis
    assert new.x_ea == 0.3 and new.aero.kappa == 0.5
    assert new.x_ac == pytest.approx(0.3, abs=1e-15) and new.x_cp_rev == 0.8
    assert new.source == case.source  # still says where it came from
    assert case.get("kappa") == 0.5 and case.get("x_ea") == 0.25  # the default EA
    geometric = new.with_(kappa=None)  # the geometric centres: kappa = x_cp_rev - x_ea
    assert (geometric.x_ac, geometric.x_cp_rev) == (0.25, 0.75)
    assert geometric.get("aero.kappa") == pytest.approx(0.45, abs=1e-15)
    assert case.get("rotor.omega") == 23.1 and case.get("elements") == 20
    assert case.blade.x_theta == 0.0 and case.mu == 0.3  # the original is unchanged
    with pytest.raises(CaseError) as info:
        case.with_(hinge_offset=9.0)
    assert info.value.field == "rotor.hinge_offset"


def test_schema_covers_every_dataclass_field():
    for table, cls in fbc.TABLES.items():
        schema = fbc._SCHEMA[table]
        assert set(schema) == {f.name for f in dataclasses.fields(cls)}
        assert all(k.kind != "any" for k in schema.values()), table


def test_docs_describe_every_key():
    doc = (REPO / "docs" / "case-file.md").read_text(encoding="utf-8")
    for table, cls in fbc.TABLES.items():
        for f in dataclasses.fields(cls):
            assert re.search(rf"`{re.escape(f.name)}`", doc), f"{table}.{f.name} undocumented"
    for key in fbc.TOP_KEYS:
        assert f"`{key}`" in doc
    # the complete example in the docs is a valid case file
    blocks = re.findall(r"```toml\n(.*?)```", doc, flags=re.S)
    assert blocks, "no TOML example in docs/case-file.md"
    import tomllib

    case = fbc.case_from_dict(tomllib.loads(max(blocks, key=len)))
    assert case.name


# ---------------------------------------------------------------------------------------
# values in a wrong unit that no blade could have
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "old, new, field, fragment",
    [
        # chord in inches (16.4 in) on an 8 m blade
        ("chord = 0.4", "chord = 16.4", "blade.chord", "shorter than the blade"),
        # x_theta in per cent of chord
        ("chord = 0.4", "chord = 0.4\nx_theta = 5.0", "blade.x_theta", "|x_theta| <= chord"),
    ],
)
def test_wrong_unit_is_refused(tmp_path, old, new, field, fragment):
    p = write(tmp_path, replace_line(MINIMAL, old, new))
    err = expect_error(p, field, fragment)
    assert "line " in str(err)


@pytest.mark.parametrize("old, new, fragment", [
    # 221 rpm written as rad/s: tip speed 1768 m/s
    ("omega = 23.0", "omega = 221.0", "rad/s (rpm * pi / 30)"),
    # radius in ft (28 ft) with omega in rad/s would still be 644 m/s
    ("radius = 8.0", "radius = 28.0", "tip speed"),
])
def test_tip_speed_above_400_is_a_warning_not_a_refusal(tmp_path, old, new, fragment):
    """Nondimensional test cases reach such tip speeds: the file loads, with a warning
    that names the key, the value and the likely unit mistake."""
    p = write(tmp_path, replace_line(MINIMAL, old, new))
    with pytest.warns(UserWarning, match=r"rotor\.omega = .*" + re.escape(fragment)) as rec:
        case = fb.load_case(p)
    assert "line " in str(rec[0].message) and case.rotor.omega * case.rotor.radius > 400


def test_plausibility_limits_are_not_too_tight(tmp_path):
    """A fast real rotor (tip speed 230 m/s) and a centre of mass at the leading edge of a
    tapered blade load; the limit is the chord at each station."""
    text = replace_line(MINIMAL, "omega = 23.0", "omega = 28.75")
    text = replace_line(text, "chord = 0.4", "r = [0.3, 8.0]\nchord = [0.5, 0.3]\nx_theta = [0.45, -0.3]")
    case = fb.load_case(write(tmp_path, text))
    assert case.rotor.omega * case.rotor.radius == pytest.approx(230.0)
    bad = replace_line(text, "x_theta = [0.45, -0.3]", "x_theta = [0.45, -0.31]")
    err = expect_error(write(tmp_path, bad, "bad.toml"), "blade.x_theta", "r = 8 m")
    assert err.value == (0.45, -0.31)


def test_a_misspelt_elastic_axis_key_is_named_before_the_missing_one(tmp_path):
    # "kapa" instead of "kappa": the unknown key is the cause, not a missing kappa
    p = tmp_path / "typo.toml"
    p.write_text('name = "x"\n[rotor]\nradius = 8.0\nhinge_offset = 0.3\nomega = 23.0\n'
                 '[blade]\nmass = 9.0\nEI = 1e5\nGJ = 1e5\nI_theta = 0.1\nchord = 0.4\n'
                 '[aero]\nrho = 1.2\nlift_slope = 5.7\nkapa = 0.5\n', encoding="utf-8")
    with pytest.raises(CaseError) as e:
        fbc.load_case(p)
    assert e.value.field == "aero.kapa" and "did you mean aero.kappa" in str(e.value)


def test_lift_slope_per_degree_is_refused():
    with pytest.raises(CaseError) as e:
        Aero(rho=1.2, lift_slope=0.1, kappa=0.5)
    assert e.value.field == "aero.lift_slope" and "per degree" in str(e.value)


def test_saved_and_loaded_cases_compare_equal_whatever_their_source(tmp_path):
    c = fbc.load_case("uniform")
    back = fbc.load_case(fbc.save_case(c, tmp_path / "u.toml"))
    assert back == c and back.source != c.source
