"""Options of a map are checked before any point runs: a bad one is an InputError naming
it, never a map of failed points (exit 0); and the grid must fit in the machine."""

from __future__ import annotations

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade import cli
from floquet_blade.errors import InputError


class Counting:
    """A factory (damped oscillator) that counts its calls."""

    def __init__(self):
        self.calls = 0

    def __call__(self, c):
        self.calls += 1
        return fb.PeriodicSystem(lambda t: np.array([[0.0, 1.0], [-1.0, -c]]), 2 * np.pi)


@pytest.mark.parametrize("options, field", [
    (dict(steps=0), "steps"), (dict(steps=-1), "steps"), (dict(steps=10 ** 9), "steps"),
    (dict(steps=2.5), "steps"), (dict(method="magnus66"), "method"),
    (dict(method="scipy"), "method"), (dict(floquet_options={"bogus": 1}), "floquet_options"),
    (dict(floquet_options={"max_steps": 0}), "floquet_options"),
    (dict(workers=0), "workers"), (dict(workers=-1), "workers"), (dict(workers=1.5), "workers"),
    (dict(max_pending=0), "max_pending"), (dict(batch_size=0), "batch_size"),
    (dict(resume="yes"), "resume"), (dict(progress="no"), "progress"),
    (dict(rtol=-1e-3), "rtol"), (dict(rtol=2.0), "rtol"),   # every point failed before
])
def test_a_bad_option_is_refused_before_any_point(options, field):
    target = Counting()
    with pytest.raises(InputError) as exc:
        fb.stability_map(target, c=[0.1, 0.2, 0.3], **{"progress": False, **options})
    assert exc.value.field == field
    assert target.calls == 0


def test_good_options_still_run():
    target = Counting()
    m = fb.stability_map(target, c=[0.1, 0.2], progress=False, steps=64, method="magnus4",
                         floquet_options={"refine": False, "schur": False}, workers=1)
    assert target.calls == 2 and not m.failed.any()
    # x'' + c x' + x = 0: |lambda| = exp(-c pi) over the period 2 pi (Liouville, a complex pair)
    assert m.spectral_radius[0] == pytest.approx(np.exp(-0.1 * np.pi), rel=1e-6)


def test_map_command_refuses_an_unknown_method_with_exit_2(tmp_path, capsys):
    out = tmp_path / "m"
    code = cli.main(["map", "uniform", "--mu", "0.1,0.2", "--method", "magnus66", "--out",
                     str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and "method = 'magnus66'" in err and "magnus6" in err
    assert not list(out.glob("*.nc"))


@pytest.mark.parametrize("axis, said", [
    ("foo=0:1:3", "foo is invalid: not a case parameter"),
    ("blade.foo=0:1:3", "blade.foo is invalid: unknown key 'foo' in [blade]"),
])
def test_map_command_refuses_an_unknown_axis_before_any_work(tmp_path, capsys, axis, said):
    out = tmp_path / "m"
    code = cli.main(["map", "uniform", "--axis", axis, "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err
    # named without a value it does not have ("foo = None"), and before the plan is printed
    assert code == 2 and said in err and "None" not in err and "points on" not in err
    assert not out.exists() or not list(out.glob("*.nc"))


def test_analyze_refuses_mu_as_text_or_bool():
    case = fb.load_case("uniform")
    for bad in ("0.3", True):
        with pytest.raises(InputError, match="mu"):
            fb.analyze(case, mu=bad)
    with pytest.raises(InputError, match="kappa"):
        fb.analyze(case, kappa="0.5")
    # the same for the system itself (it converted "0.5" before)
    for kw in (dict(kappa="0.5"), dict(mu="0.3"), dict(mu=True)):
        with pytest.raises(InputError, match=next(iter(kw))):
            fb.build_system(case, **kw)


def test_an_axis_of_a_billion_points_is_refused_at_once():
    from floquet_blade.maps.grid import parse_grid

    with pytest.raises(InputError, match="at most 100000 values per axis"):
        parse_grid("0:1:1e9", "--mu")


def test_a_grid_larger_than_memory_is_refused_with_an_estimate(monkeypatch):
    from floquet_blade.case import plausibility

    monkeypatch.setattr(plausibility, "_available_memory", lambda: 2.0 ** 30)  # 1 GiB
    target = Counting()
    with pytest.raises(InputError, match=r"GiB .* 1 GiB available .* on one core") as exc:
        fb.stability_map(target, c=np.linspace(0, 1, 3000), d=np.zeros(3000), progress=False)
    assert exc.value.field == "axes" and target.calls == 0
