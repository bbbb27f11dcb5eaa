"""Air resonance: rigid flap-lag blades with aerodynamics on a hub with fuselage roll and pitch
(floquet_blade/rotor/air_resonance.py, docs/ground-resonance.md "Air resonance").

Independent truth used here:
- the inertial coupling matrices against Lagrange's equations of the blade's kinetic energy
  in the moving body frame, derived with sympy (exact rotation matrices to second order in
  the body's angles, exact blade kinematics with hinge offset, hub height, coning, lag);
- limits with known answers: no aerodynamics and no coning -> the mechanical ground-resonance
  rotor of rotor/hub.py; the body held (its inertia and springs huge) -> each blade's
  isolated flap-lag eigenvalues / Floquet exponents, with the error falling like the
  coupling's 1/mass;
- exact identities: the isotropic hover rotor's rotating-frame Floquet exponents equal its
  multiblade eigenvalues modulo i; Liouville's formula in forward flight;
- closed forms of the rigid rotor's aerodynamic roll and pitch damping;
- the classic air-resonance coupling (Ormiston 1977, Bousman 1981) in shape.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade.errors import CaseError
from floquet_blade.rotor.multiblade import to_multiblade

import sympy as sp  # the test extra: the independent derivation
from lagrange import total_derivative

TWO_PI = 2 * math.pi


# ---------------------------------------------------------------------------------------
# sympy: Lagrange's equations of one blade on the moving body
# ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def lagrange():
    """``f(m_b, S_b, I_b, e, h, psi0, t, beta, zeta, beta', zeta', beta'', zeta'')`` ->
    ``(M, C, K)`` (6 x 6 in ``beta, zeta, x, y, phi, theta``) of the linearized Lagrange
    equations of one blade at azimuth ``t + psi0`` about the body at rest, and ``dH_z/dt``,
    the rate of the blade's angular momentum about the shaft (time in azimuth, Omega = 1).

    The blade: a line of mass along ``e1(beta, zeta)`` from a hinge at ``e`` on an arm
    turning with the shaft, the shaft on the body at ``h`` above the body's centre
    ``(x, y, 0)``, the body turned by ``Rx(-phi) Ry(theta)`` (expanded to second order in the
    angles, which is what the linear equations need). ``T = 1/2 int m |v|^2`` with
    ``int m = m_b``, ``int m rho = S_b``, ``int m rho^2 = I_b``."""
    t = sp.symbols("t")
    mb, Sb, Ib, e, h, psi0 = sp.symbols("m_b S_b I_b e h psi0")
    Q0 = sp.symbols("b z X Y F H")
    Q1 = sp.symbols("bd zd Xd Yd Fd Hd")
    Q2 = sp.symbols("bdd zdd Xdd Ydd Fdd Hdd")
    beta, zeta, x, y, phi, theta = Q0
    Kx = sp.Matrix([[0, 0, 0], [0, 0, -1], [0, 1, 0]])
    Ky = sp.Matrix([[0, 0, 1], [0, 0, 0], [-1, 0, 0]])
    a, b = -phi, theta
    Rb = (sp.eye(3) + a * Kx + b * Ky + a ** 2 / 2 * Kx * Kx + b ** 2 / 2 * Ky * Ky
          + a * b * Kx * Ky)
    c, s = sp.cos(t + psi0), sp.sin(t + psi0)
    P = sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    e1 = sp.Matrix([sp.cos(zeta) * sp.cos(beta), sp.sin(zeta), sp.cos(zeta) * sp.sin(beta)])
    r0 = sp.Matrix([x, y, 0]) + Rb * (sp.Matrix([0, 0, h]) + P * sp.Matrix([e, 0, 0]))
    r1 = Rb * P * e1

    def ddt(f):
        return total_derivative(f, t, Q0, Q1, Q2)

    v0, v1 = ddt(r0), ddt(r1)
    T = mb / 2 * v0.dot(v0) + Sb * v0.dot(v1) + Ib / 2 * v1.dot(v1)
    zero = {q: 0 for q in Q0[2:] + Q1[2:] + Q2[2:]}
    M, C, K = sp.zeros(6, 6), sp.zeros(6, 6), sp.zeros(6, 6)
    for i in range(6):
        Ei = ddt(T.diff(Q1[i])) - T.diff(Q0[i])
        for j in range(6):
            M[i, j] = Ei.diff(Q2[j]).xreplace(zero)
            C[i, j] = Ei.diff(Q1[j]).xreplace(zero)
            K[i, j] = Ei.diff(Q0[j]).xreplace(zero)
    Hz = (mb * r0.cross(v0) + Sb * (r0.cross(v1) + r1.cross(v0)) + Ib * r1.cross(v1))[2]
    dHz = ddt(Hz).xreplace(zero)
    args = (mb, Sb, Ib, e, h, psi0, t) + Q0[:2] + Q1[:2] + Q2[:2]
    return sp.lambdify(args, [M, C, K, dHz], "numpy", cse=True)


def _ar_case(**changes):
    """The bundled air-resonance case with every coupling term non-zero: hinge offset,
    hub height, roll and pitch, coning and lag offset (collective and drag)."""
    base = {"theta_0": 0.2, "c_d0": 0.02, "hub.height": 0.3}
    base.update(changes)
    return fb.load_case("air_resonance").with_(**base)


def _motion(p):
    """A periodic flap-lag motion with rates and accelerations (for the periodic check)."""
    b = 0.08 + 0.03 * np.cos(p) - 0.02 * np.sin(p) + 0.01 * np.cos(2 * p)
    bd = -0.03 * np.sin(p) - 0.02 * np.cos(p) - 0.02 * np.sin(2 * p)
    bdd = -0.03 * np.cos(p) + 0.02 * np.sin(p) - 0.04 * np.cos(2 * p)
    z = -0.04 + 0.015 * np.sin(p) + 0.01 * np.cos(p)
    zd = 0.015 * np.cos(p) - 0.01 * np.sin(p)
    zdd = -0.015 * np.sin(p) - 0.01 * np.cos(p)
    return np.stack([b, z, bd, zd], -1), np.stack([bdd, zdd], -1)


def _compare(lagrange, system, psi, motion=None):
    """Library (inertia only) and sympy matrices: returns the blocks' largest differences
    relative to the matrices' size, and the sympy roll-row / pitch-column correction."""
    rot = system._rotor
    nb, N = rot.nb, rot.N
    M, R, _ = system.second_order(np.array([psi]), aero=False, motion=motion)
    M, R = M[0], R[0]
    body = list(range(2 * nb, N))
    blade = list(range(2 * nb))
    Ms, Cs, Ks = np.zeros((N, N)), np.zeros((N, N)), np.zeros((N, N))
    dHz = 0.0
    for k0 in range(nb):
        bl = rot.blades[k0]                 # each blade its own (a mistuned rotor)
        pk = np.array([psi + TWO_PI * k0 / nb])
        if motion is None:
            X = bl.eq.state(pk)
            acc = np.zeros((1, 2))
        else:
            X, acc = motion(pk)
        out = lagrange(bl.m_b, bl.S_b, bl.I_b, rot.e, rot.h, TWO_PI * k0 / nb, psi,
                       X[0, 0], X[0, 1], X[0, 2], X[0, 3], acc[0, 0], acc[0, 1])
        idx = [k0, nb + k0] + body
        for A_, B_ in zip((Ms, Cs, Ks), out[:3]):
            A_[np.ix_(idx, idx)] += np.array(B_, dtype=float)
        dHz += float(out[3])
    Ml, Cl, Kl = M.copy(), -R[:, N:2 * N], -R[:, :N]
    ib = np.ix_(body, body)
    Ml[ib] -= rot.Mu
    Cl[ib] -= rot.Cu
    Kl[ib] -= rot.Ku
    res = {}
    for name, A_, B_ in (("M", Ml, Ms), ("C", Cl, Cs), ("K", Kl, Ks)):
        scale = np.abs(B_).max()
        res[name] = {blk: float(np.abs(A_[np.ix_(r, c)] - B_[np.ix_(r, c)]).max() / scale)
                     for blk, (r, c) in {"blade-body": (blade, body),
                                         "body-blade": (body, blade),
                                         "body-body": (body, body)}.items()}
        res[name + "diff"] = A_ - B_
    # the blades' own mass (I_b diag(cos^2 zeta, 1)) scales their rows against the body's
    # loads on them: compared too (their C, K blocks are the isolated blade's, with its
    # aerodynamics)
    bb = np.ix_(blade, blade)
    res["M"]["blade-blade"] = float(np.abs(Ml[bb] - Ms[bb]).max() / np.abs(Ms).max())
    return res, dHz, M


def test_inertial_coupling_equals_the_lagrangian_in_hover(lagrange):
    system = fb.build_rotor(_ar_case())
    rot = system._rotor
    X0 = rot.blades[0].eq.states[0]
    assert abs(X0[0]) > 0.05 and abs(X0[1]) > 0.01          # coned and lagging
    assert rot.e > 0 and rot.h > 0 and rot.rotations == ("roll", "pitch")
    for psi in (0.0, 0.37, 1.9):
        res, _, M = _compare(lagrange, system, psi)
        for name in "MCK":
            for blk, err in res[name].items():
                # exact expressions: round-off only (matrices of size ~1)
                assert err < 1e-12, (psi, name, blk, err)
        assert np.abs(M - M.T).max() < 1e-15 * np.abs(M).max()


def test_inertial_coupling_equals_the_lagrangian_for_a_mistuned_rotor(lagrange):
    """Blade 2 heavier (its own m_b, S_b, I_b and equilibrium): the blades' hinge-offset
    masses no longer cancel in the body's rows (``sum_k m_k e j_k``, ``sum_k S_k ...``),
    which the isotropic rotor cannot show."""
    m_b, S_b, I_b = fb.load_case("air_resonance").rigid_blade()
    system = fb.build_rotor(_ar_case(**{"blades.2.m_b": 1.2 * m_b, "blades.2.S_b": 1.15 * S_b,
                                        "blades.2.I_b": 1.1 * I_b}))
    rot = system._rotor
    assert not system.isotropic and rot.blades[1].m_b > rot.blades[0].m_b
    for psi in (0.0, 1.9):
        res, _, M = _compare(lagrange, system, psi)
        for name in "MCK":
            for blk, err in res[name].items():
                assert err < 1e-12, (psi, name, blk, err)


def test_inertial_coupling_equals_the_lagrangian_about_a_periodic_motion(lagrange):
    """A flap-lag motion with rates and accelerations (the forward-flight terms). The body
    equations here are in body axes; the fixed-axis Lagrangian's roll row differs by the
    steady inertial torque about the shaft times pitch, ``-dH_z/dt theta`` (the tilt of the
    torque vector, which the body-axis form leaves to the loads that balance the torque),
    and nowhere else."""
    system = fb.build_rotor(_ar_case())
    nb = system.blades
    iroll, ipitch = 2 * nb + 2, 2 * nb + 3
    for psi in (0.0, 0.37, 1.9):
        res, dHz, M = _compare(lagrange, system, psi, motion=_motion)
        for name in "MC":
            for blk, err in res[name].items():
                assert err < 1e-12, (psi, name, blk, err)
        D = res["Kdiff"].copy()
        D[:2 * nb, :2 * nb] = 0.0            # the blades' own equations: the isolated model
        assert abs(dHz) > 1e-6           # the motion accelerates the lag: a torque
        assert abs(D[iroll, ipitch] - dHz) < 1e-12 * abs(dHz)
        D[iroll, ipitch] = 0.0
        assert np.abs(D).max() < 1e-12 * 0.04
        assert np.abs(M - M.T).max() < 1e-15 * np.abs(M).max()


# ---------------------------------------------------------------------------------------
# limits
# ---------------------------------------------------------------------------------------
def _mbc_eigenvalues(system):
    psi = np.linspace(0, TWO_PI, 5, endpoint=False)
    AF = to_multiblade(system.sample(psi), psi, system.layout)
    assert np.abs(AF - AF[0]).max() < 1e-12 * np.abs(AF).max()
    return np.linalg.eigvals(AF[0])


def test_without_aerodynamics_and_coning_it_is_the_ground_resonance_rotor():
    """Hammond's rotor (cases/hammond1974.toml) with the flap added (a stiff flap spring,
    no precone, aerodynamics off: rho = 1e-12): with zero coning the flap decouples
    exactly from the lag and the in-plane hub, and the lag and hub modes are those of the
    mechanical ground-resonance system of rotor/hub.py."""
    gr = fb.load_case("hammond1974")
    ar = gr.with_(**{"radius": 7.0, "chord": 0.4, "aero.rho": 1e-12, "aero.lift_slope": 5.73,
                     "model.air_resonance": True, "flap_spring": 1e8})
    s_ar, s_gr = fb.build_rotor(ar), fb.build_rotor(gr)
    assert type(s_ar).__name__ == "AirResonanceSystem" and s_ar.n == 20 and s_gr.n == 12
    e_ar, e_gr = _mbc_eigenvalues(s_ar), _mbc_eigenvalues(s_gr)
    lag_hub = e_ar[np.abs(e_ar.imag) < 3.0]          # the flap modes are at 8.9 per rev
    assert lag_hub.size == e_gr.size
    scale = np.abs(e_gr).max()
    for s in e_gr:
        assert np.min(np.abs(lag_hub - s)) < 1e-12 * scale
    # a lower flap spring changes nothing either (no coning, no coupling)
    e2 = _mbc_eigenvalues(fb.build_rotor(ar.with_(flap_spring=1e4)))
    for s in e_gr:
        assert np.min(np.abs(e2 - s)) < 1e-12 * scale


def test_frozen_flap_with_roll_is_the_ground_resonance_rotor_with_the_disc_inertia():
    """With the fuselage's roll (and the hub 1.5 m above it) the flap frozen by a stiff
    spring makes the rotor a rigid disc in tilt: the lag-only model of rotor/hub.py counts
    the blades as point masses at the hub for the rotations, the disc adds its own inertia
    about a diameter, ``Nb/2 (I_b + 2 e S_b + e^2 m_b)``. So the air-resonance rotor tends to
    the lag-only rotor whose I_roll has that added, with an error falling like the flap
    spring's ``1/k_beta`` (roll alone: the disc's gyroscopic moment needs pitch as well)."""
    gr = fb.load_case("hammond1974").with_(**{"hub.I_roll": 9000.0, "hub.k_roll": 3.0e6,
                                              "hub.c_roll": 2.0e4, "hub.height": 1.5})
    m_b, S_b, I_b = gr.rigid_blade()
    e, nb = gr.rotor.hinge_offset, gr.rotor.blades
    disc = nb / 2 * (I_b + 2 * e * S_b + e * e * m_b)
    e_gr = _mbc_eigenvalues(fb.build_rotor(gr.with_(**{"hub.I_roll": 9000.0 + disc})))
    scale = np.abs(e_gr).max()
    errs = []
    for kb in (1e9, 1e10):
        ar = gr.with_(**{"radius": 7.0, "chord": 0.4, "aero.rho": 1e-12,
                         "aero.lift_slope": 5.73, "model.air_resonance": True,
                         "flap_spring": kb})
        ev = _mbc_eigenvalues(fb.build_rotor(ar))
        ev = ev[np.abs(ev.imag) < 5.0]                   # the flap modes are far above
        assert ev.size == e_gr.size
        errs.append(max(np.min(np.abs(ev - s)) for s in e_gr) / scale)
    assert errs[1] < 1e-5
    assert 8 < errs[0] / errs[1] < 12


def test_rotor_inertia_and_gyroscopic_moment_on_the_body_closed_form():
    """The unconed, unlagged rotor's inertial terms on the body (Nb >= 3): mass ``Nb m_b``
    with the hub's lever ``h``, inertia about each diameter
    ``Nb m_b h^2 + Nb/2 (I_b + 2 e S_b + e^2 m_b)``, and the gyroscopic moment of its spin,
    ``-w x H`` on the body with ``H = Nb (I_b + 2 e S_b + e^2 m_b) Omega k`` (per Omega:
    ``C[roll, pitch] = -H``, ``C[pitch, roll] = +H`` in ``M u'' + C u' + K u``), no
    stiffness (no thrust, the blades' centrifugal forces cancel)."""
    case = fb.load_case("air_resonance").with_(theta_0=0.0, inflow=0.0, c_d0=0.0,
                                               **{"hub.height": 0.3})
    system = fb.build_rotor(case)
    rot = system._rotor
    nb, N = rot.nb, rot.N
    bd = rot.blades[0]
    m_b, S_b, I_b, e, h = bd.m_b, bd.S_b, bd.I_b, rot.e, rot.h
    Ip = I_b + 2 * e * S_b + e * e * m_b
    body = list(range(2 * nb, N))
    for psi in (0.0, 0.8):
        M, R, _ = system.second_order(np.array([psi]), aero=False)
        Mu = M[0][np.ix_(body, body)] - rot.Mu
        Cu = -R[0][np.ix_(body, [N + b for b in body])] - rot.Cu
        Ku = -R[0][np.ix_(body, body)] - rot.Ku
        mr = nb * m_b
        want_M = np.array([[mr, 0, 0, mr * h], [0, mr, mr * h, 0],
                           [0, mr * h, mr * h * h + nb / 2 * Ip, 0],
                           [mr * h, 0, 0, mr * h * h + nb / 2 * Ip]])
        want_C = np.zeros((4, 4))
        want_C[2, 3], want_C[3, 2] = -nb * Ip, nb * Ip
        assert np.abs(Mu - want_M).max() < 1e-13 * want_M.max()
        assert np.abs(Cu - want_C).max() < 1e-13 * nb * Ip
        assert np.abs(Ku).max() < 1e-13 * nb * Ip


def _held(case, scale):
    """The body held: inertias and springs times ``scale`` (frequencies kept)."""
    h = case.hub
    return case.with_(**{f"hub.{k}": getattr(h, k) * scale for k in
                         ("m_x", "m_y", "k_x", "k_y", "c_x", "c_y", "I_roll", "I_pitch",
                          "k_roll", "k_pitch")})


def _isolated(case, **changes):
    """The same blade as an isolated rigid flap-lag case (no hub)."""
    c = dataclasses.replace(case, hub=None,
                            model=dataclasses.replace(case.model, air_resonance=False))
    return c.with_(**changes) if changes else c


def _mod_i(a, b):
    d = a - b
    return abs(d.real) + abs(d.imag - round(d.imag))


def test_body_held_hover_gives_the_isolated_blade():
    case = _ar_case(c_d0=0.01)
    iso = fb.flap_lag_system(fb.equilibrium(case).blade, fb.equilibrium(case).flight,
                             inflow=fb.equilibrium(case).flight.inflow)
    s_iso = np.linalg.eigvals(iso(0.0))
    errs = []
    for scale in (1e6, 1e7):
        ev = _mbc_eigenvalues(fb.build_rotor(_held(case, scale)))
        # every isolated root Nb times among the rotor's (modulo i: collective, cyclic)
        err = 0.0
        for s in s_iso:
            d = np.sort([_mod_i(x, s) for x in ev])
            assert d[2] < 1e-3
            err = max(err, d[2])
        errs.append(err)
    # the coupling falls like 1/scale: first-order convergence, and small
    assert errs[1] < 1e-6
    assert 5 < errs[0] / errs[1] < 20


def test_body_held_forward_flight_gives_the_isolated_blade_floquet():
    """Forward flight (the reversed-flow boundary on the span): the held rotor's Floquet
    exponents (multiblade, over 1/Nb rev) hold each isolated blade's exponent Nb times,
    modulo i, with an error falling like 1/scale."""
    case = _ar_case(mu=0.25, theta_0=0.15)
    s_iso = fb.analyze(_isolated(case)).exponents
    errs = []
    for scale in (1e6, 1e7):
        system = fb.build_rotor(_held(case, scale))
        assert len(system.edges) > 0
        res = fb.multiblade(system)
        assert res.method == "floquet" and res.floquet.status == 0
        errs.append(max(np.sort([_mod_i(x, s) for x in res.exponents])[2] for s in s_iso))
    assert errs[1] < 1e-7
    assert 5 < errs[0] / errs[1] < 20


def test_isotropic_hover_floquet_equals_multiblade_eigenvalues():
    system = fb.build_rotor(fb.load_case("air_resonance"))
    ev = _mbc_eigenvalues(system)
    fl = fb.floquet(system, rtol=1e-11)
    for s in fl.exponents:
        assert min(_mod_i(s, x) for x in ev) < 1e-8
    assert fb.multiblade(system).method == "eigenvalues"


def test_liouville_in_forward_flight():
    """``sum of exponents = (1/2 pi) int tr A(psi) dpsi`` (reversed flow off: A is smooth
    and the trapezoidal rule on 256 azimuths is exact to round-off)."""
    case = _ar_case(mu=0.3, theta_0=0.12, **{"aero.reversed_flow": False})
    system = fb.build_rotor(case)
    fl = fb.floquet(system, rtol=1e-11)
    psi = np.linspace(0, TWO_PI, 256, endpoint=False)
    mean_trace = float(np.mean(np.trace(system.sample(psi), axis1=1, axis2=2)))
    total = float(np.sum(fl.exponents.real))
    assert abs(total - mean_trace) < 1e-8 * np.sum(np.abs(fl.exponents.real))
    assert not np.allclose(system(0.0), system(0.5))             # periodic, not constant


# ---------------------------------------------------------------------------------------
# aerodynamic coupling: closed forms
# ---------------------------------------------------------------------------------------
def test_rigid_rotor_roll_and_pitch_damping_closed_form():
    """No pitch, no inflow, no drag: no coning and no lag, and the aerodynamic moment of a
    roll rate on the rotor is ``-Nb gamma I_b / 16 (B^4 - x_0^4) phi'`` (per Omega: each
    section sees ``u_P = -x phi' sin psi_k``), the blade's flap force
    ``gamma I_b / 8 (B^4 - x_0^4) sin psi_k phi'`` (and ``cos psi_k theta'`` for pitch)."""
    case = fb.load_case("air_resonance").with_(theta_0=0.0, inflow=0.0, c_d0=0.0)
    system = fb.build_rotor(case)
    rot = system._rotor
    nb, N = rot.nb, rot.N
    bl = rot.blades[0].blade
    assert np.abs(rot.blades[0].eq.states[0][:2]).max() < 1e-14
    g = bl.gamma * rot.blades[0].I_b
    span4 = bl.tip_loss ** 4 - bl.root ** 4
    for psi in (0.0, 0.4):
        M1, R1, _ = system.second_order(np.array([psi]))
        M0, R0, _ = system.second_order(np.array([psi]), aero=False)
        dR = (R1 - R0)[0]
        for i, name in ((2, "roll"), (3, "pitch")):
            row, col = 2 * nb + i, N + 2 * nb + i
            assert abs(dR[row, col] + nb * g * span4 / 16) < 1e-12 * g
            for k0 in range(nb):
                pk = psi + TWO_PI * k0 / nb
                trig = math.sin(pk) if name == "roll" else math.cos(pk)
                assert abs(dR[k0, col] - g / 8 * span4 * trig) < 1e-12 * g


def test_blade_motion_loads_on_the_body_closed_form():
    """The blades' own aerodynamic loads on the body (no pitch, no inflow: no coning; drag
    lags the blade by ``zeta_0``). A flap rate ``beta'`` gives the section
    ``du_P = x cos(zeta_0) beta'`` and the lift ``-x^2 cos(zeta_0) beta'`` (per
    ``1/2 rho a c (Omega R)^2``), up, at ``s(x) = e i_k + (x R - e) e1``: the body's roll and
    pitch moments are its moment about the centre; a lag rate ``zeta'`` gives the drag
    ``2 (c_d0/a) x^2 zeta'`` against ``e2``: the in-plane force
    ``-gamma I_b / 2R 2 (c_d0/a) (B^3 - x_0^3)/3 zeta' e2``, acting at the hub's height ``h``
    for the roll and pitch."""
    case = fb.load_case("air_resonance").with_(theta_0=0.0, inflow=0.0, c_d0=0.02,
                                               **{"hub.height": 0.3})
    system = fb.build_rotor(case)
    rot = system._rotor
    nb, N = rot.nb, rot.N
    bd = rot.blades[0]
    X0 = bd.eq.states[0]
    assert abs(X0[0]) < 1e-14 and X0[1] < -1e-3                 # unconed, lagging
    g = bd.blade.gamma * bd.I_b
    a, B, dr, z0, h = bd.blade.root, bd.blade.tip_loss, bd.blade.drag_ratio, X0[1], rot.h
    psi = 0.9
    M1, R1, _ = system.second_order(np.array([psi]))
    M0, R0, _ = system.second_order(np.array([psi]), aero=False)
    dR = (R1 - R0)[0]
    x_, y_, roll, pitch = 2 * nb, 2 * nb + 1, 2 * nb + 2, 2 * nb + 3
    for k0 in range(nb):
        pk = psi + TWO_PI * k0 / nb
        i = np.array([math.cos(pk), math.sin(pk), 0.0])
        j = np.array([-math.sin(pk), math.cos(pk), 0.0])
        kk = np.array([0.0, 0.0, 1.0])
        # flap rate
        col = N + k0
        I2, I3 = (B ** 3 - a ** 3) / 3, (B ** 4 - a ** 4) / 4
        e, R = rot.e, rot.R
        r_i = e * I2 + math.cos(z0) * (R * I3 - e * I2)      # int x^2 s(x) dx, in-plane
        r_j = math.sin(z0) * (R * I3 - e * I2)
        Mo = g / (2 * R) * math.cos(z0) * (r_i * j - r_j * i)   # int s x (-x^2 cz k) dx
        assert e > 0 and abs(z0) > 1e-3
        assert abs(dR[roll, col] + Mo[0]) < 1e-12 * g
        assert abs(dR[pitch, col] - Mo[1]) < 1e-12 * g
        # lag rate
        col = N + nb + k0
        e2 = -math.sin(z0) * i + math.cos(z0) * j
        F = -g / (2 * rot.R) * 2 * dr * (B ** 3 - a ** 3) / 3 * e2
        Mo = np.cross(h * kk, F)
        for row, want in ((x_, F[0]), (y_, F[1]), (roll, -Mo[0]), (pitch, Mo[1])):
            assert abs(dR[row, col] - want) < 1e-12 * g, (k0, row)


def _aero_loads(rot, k0, psi, X, u, ud, gauss=8):
    """Blade ``k0``'s aerodynamic generalized forces ``Q_beta, Q_zeta`` and the body's
    ``[F_x, F_y, -M_x, M_y]`` (translations in fixed axes: the force turned with the body),
    nonlinear, from vectors: the section at ``x`` sits at ``s(x) = h k + e i + (x R - e) e1``
    and moves with ``x R (e1' + k x e1)`` (the blade's own motion, hinges on the shaft as in
    the isolated blade) ``+ v_c + w x s(x)``; the free stream ``(mu, 0, 0)`` turned into
    body axes by the pitch ``theta``; the inflow ``lambda`` along the shaft. The span is
    split at the reversed-flow boundary (``u_T`` is linear in ``x``), each side integrated by
    Gauss-Legendre (exact for these polynomials)."""
    bd = rot.blades[k0]
    bl, fl = bd.blade, bd.eq.flight
    R, e, h, nb = rot.R, rot.e, rot.h, rot.nb
    pk = psi + TWO_PI * k0 / nb
    b, z, bdot, zdot = X[:4]
    i = np.array([math.cos(pk), math.sin(pk), 0.0])
    j = np.array([-math.sin(pk), math.cos(pk), 0.0])
    kk = np.array([0.0, 0.0, 1.0])
    H = lambda a, b_, c: a * i + b_ * j + c * kk                       # noqa: E731
    e1 = H(math.cos(z) * math.cos(b), math.sin(z), math.cos(z) * math.sin(b))
    e2 = H(-math.sin(z) * math.cos(b), math.cos(z), -math.sin(z) * math.sin(b))
    e3 = H(-math.sin(b), 0.0, math.cos(b))
    e1d = math.cos(z) * e3 * bdot + e2 * zdot
    names = ["x_h", "y_h"] + list(rot.rotations)
    val = dict(zip(names, u))
    rate = dict(zip(names, ud))
    th = val.get("pitch", 0.0)
    al = np.array([-val.get("roll", 0.0), th, 0.0])
    w = np.array([-rate.get("roll", 0.0), rate.get("pitch", 0.0), 0.0])
    vc = np.array([rate["x_h"], rate["y_h"], 0.0])
    air = np.array([fl.mu * math.cos(th), 0.0, fl.mu * math.sin(th) - fl.inflow])

    def section(x):
        s_ = h * kk + e * i + (x * R - e)[:, None] * e1
        v = x[:, None] * (e1d + np.cross(kk, e1)) + (vc + np.cross(w, s_)) / R - air
        return s_, v @ e2, v @ e3

    a_, b_ = bl.root, bl.tip_loss
    _, ut2, _ = section(np.array([a_, b_]))
    cuts = [a_, b_]
    if bl.reversed_flow and ut2[0] * ut2[1] < 0:
        cuts = [a_, a_ - ut2[0] * (b_ - a_) / (ut2[1] - ut2[0]), b_]
    xg, wg = np.polynomial.legendre.leggauss(gauss)
    F, M, Qb, Qz = np.zeros(3), np.zeros(3), 0.0, 0.0
    c = 0.5 * bl.gamma * bd.I_b
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        x = lo + 0.5 * (hi - lo) * (xg + 1)
        wt = 0.5 * (hi - lo) * wg
        s_, uT, uP = section(x)
        theta = fl.root_pitch(pk) + fl.twist * x
        fz, fx = fb.section_loads(theta, uT, uP, bl.drag_ratio, reversed_flow=bl.reversed_flow)
        f = fz[:, None] * e3 - fx[:, None] * e2
        F += c / R * wt @ f
        M += c / R * wt @ np.cross(s_, f)
        Qb += c * math.cos(z) * np.sum(wt * x * fz)
        Qz += -c * np.sum(wt * x * fx)
    Ry = np.array([[math.cos(th), 0, math.sin(th)], [0, 1, 0], [-math.sin(th), 0, math.cos(th)]])
    ph = -al[0]
    Rx = np.array([[1, 0, 0], [0, math.cos(ph), math.sin(ph)], [0, -math.sin(ph), math.cos(ph)]])
    Ff = Rx @ Ry @ F                                  # Rx(-phi) Ry(theta): body -> fixed
    gen = [Ff[0], Ff[1]] + [(-M[0] if a == "roll" else M[1]) for a in rot.rotations]
    return np.array([Qb, Qz]), np.array(gen)


@pytest.mark.parametrize("changes", [
    {"mu": 0.25, "theta_0": 0.12, "aero.reversed_flow": False},
    {"mu": 0.3, "theta_0": 0.12},                        # the reversed-flow boundary on
])
def test_aerodynamic_coupling_equals_differences_of_the_nonlinear_loads(changes):
    """Every aerodynamic coupling entry (the body's rates, translation velocities and pitch
    attitude on the blades and on the body; the blades' states on the body, with the
    steady loads turning and moving with the blade) against central differences of the
    nonlinear loads computed from vectors (:func:`_aero_loads`), in forward flight about
    the periodic equilibrium; with reversed flow the boundary's motion (the in-plane load's
    jump) is in both."""
    system = fb.build_rotor(_ar_case(**changes))
    rot = system._rotor
    nb, N, nh = rot.nb, rot.N, rot.nh
    psi = 0.3 if "aero.reversed_flow" in changes else 4.3   # 4.3: boundary on the span
    M1, R1, _ = system.second_order(np.array([psi]))
    M0, R0, _ = system.second_order(np.array([psi]), aero=False)
    dR, dM = (R1 - R0)[0], (M1 - M0)[0]
    assert np.abs(dM).max() == 0.0                      # quasi-steady: no aerodynamic mass
    hsl = 1e-6
    scale = rot.blades[0].blade.gamma * rot.blades[0].I_b
    for k0 in range(nb):
        pk = psi + TWO_PI * k0 / nb
        X = rot.blades[k0].eq.state(np.array([pk]))[0][:4]
        u0, v0 = np.zeros(nh), np.zeros(nh)
        # the body's columns: displacements and rates, on the blade's rows and the body's
        for col in range(2 * nh):
            du = np.zeros(2 * nh)
            du[col] = hsl
            qp, gp = _aero_loads(rot, k0, psi, X, u0 + du[:nh], v0 + du[nh:])
            qm, gm = _aero_loads(rot, k0, psi, X, u0 - du[:nh], v0 - du[nh:])
            gcol = 2 * nb + col if col < nh else N + 2 * nb + col - nh
            want = (qp - qm) / (2 * hsl)
            got = dR[[k0, nb + k0], gcol]
            assert np.abs(got - want).max() < 1e-7 * scale, (k0, col, got, want)
        # the blade's columns on the body's rows (summed over blades in the library: the
        # body rows of blade k0's own columns hold blade k0 alone)
        for jj, gcol in enumerate((k0, nb + k0, N + k0, N + nb + k0)):
            dX = np.zeros(4)
            dX[jj] = hsl
            _, gp = _aero_loads(rot, k0, psi, X + dX, u0, v0)
            _, gm = _aero_loads(rot, k0, psi, X - dX, u0, v0)
            want = (gp - gm) / (2 * hsl)
            got = dR[2 * nb:N, gcol]
            assert np.abs(got - want).max() < 1e-7 * scale, (k0, jj, got, want)


@pytest.mark.parametrize("changes", [
    {"mu": 0.25, "theta_0": 0.12, "aero.reversed_flow": False},
    {"mu": 0.3, "theta_0": 0.12},                        # the reversed-flow boundary on
])
def test_aerodynamic_body_on_body_terms_equal_differences_of_the_nonlinear_loads(changes):
    """The body's own columns (displacements, rates) on the body's rows: the rotor's
    aerodynamic force and moment from the body's motion (its rates and translation
    velocities, the free stream's tilt with the pitch attitude, the steady force turning
    with the body), summed over the blades, against central differences of the nonlinear
    loads of :func:`_aero_loads` (forward flight, about the periodic equilibrium; hinge
    offset, hub height, coning, lag and roll and pitch all non-zero). The library's
    aerodynamic part is ``R(aero) - R(no aero)``: the tilt of the steady force in the
    translations counts the aerodynamic force only there, as the reference's turned force
    does."""
    system = fb.build_rotor(_ar_case(**changes))
    rot = system._rotor
    nb, N, nh = rot.nb, rot.N, rot.nh
    psi = 0.3 if "aero.reversed_flow" in changes else 4.3
    _, R1, _ = system.second_order(np.array([psi]))
    _, R0, _ = system.second_order(np.array([psi]), aero=False)
    dR = (R1 - R0)[0]
    hsl = 1e-6
    scale = rot.blades[0].blade.gamma * rot.blades[0].I_b
    u0 = np.zeros(nh)
    Xs = [rot.blades[k0].eq.state(np.array([psi + TWO_PI * k0 / nb]))[0][:4]
          for k0 in range(nb)]
    for col in range(2 * nh):
        du = np.zeros(2 * nh)
        du[col] = hsl
        want = np.zeros(nh)
        for k0 in range(nb):
            _, gp = _aero_loads(rot, k0, psi, Xs[k0], u0 + du[:nh], u0 + du[nh:])
            _, gm = _aero_loads(rot, k0, psi, Xs[k0], u0 - du[:nh], u0 - du[nh:])
            want += (gp - gm) / (2 * hsl)
        gcol = 2 * nb + col if col < nh else N + 2 * nb + col - nh
        got = dR[2 * nb:N, gcol]
        assert np.abs(want).max() > 1e-4 * scale or col < 2      # the term is there
        assert np.abs(got - want).max() < 1e-7 * scale, (col, got, want)


def test_pitch_attitude_tilts_the_free_stream():
    """Nose up in forward flight: the air comes up through the disc by ``mu theta``; with no
    pitch, inflow or drag (so no motion), the flap force per pitch angle is
    ``gamma I_b mu / 2 int x (x + mu sin psi_k) dx`` (reversed flow off)."""
    case = fb.load_case("air_resonance").with_(theta_0=0.0, inflow=0.0, c_d0=0.0, mu=0.3,
                                               **{"aero.reversed_flow": False})
    system = fb.build_rotor(case)
    rot = system._rotor
    nb, N = rot.nb, rot.N
    bl = rot.blades[0].blade
    g = bl.gamma * rot.blades[0].I_b
    a, B, mu = bl.root, bl.tip_loss, 0.3
    M1, R1, _ = system.second_order(np.array([0.7]))
    M0, R0, _ = system.second_order(np.array([0.7]), aero=False)
    dR = (R1 - R0)[0]
    for k0 in range(nb):
        pk = 0.7 + TWO_PI * k0 / nb
        want = g * mu / 2 * ((B ** 3 - a ** 3) / 3 + mu * math.sin(pk) * (B ** 2 - a ** 2) / 2)
        assert abs(dR[k0, 2 * nb + 3] - want) < 1e-12 * g


# ---------------------------------------------------------------------------------------
# physics in shape
# ---------------------------------------------------------------------------------------
def test_regressive_lag_couples_with_body_roll():
    """Air resonance (Ormiston, "Aeromechanical stability of soft inplane hingeless rotor
    helicopters", 3rd European Rotorcraft Forum, 1977; Bousman, JAHS 26(1), 1981): the
    regressive lag mode of a soft-inplane rotor, lightly damped in the rotating frame, loses
    its damping where its fixed-frame frequency ``(1 - nu_zeta) Omega`` meets the body's roll
    frequency, and the mode there is a coupled lag-roll motion; away from it, and with the
    body held, it is the isolated blade's lag mode. Shape only (the case's numbers are
    assumptions, cases/air_resonance.toml)."""
    case = fb.load_case("air_resonance")
    omega = np.linspace(40.0, 100.0, 25)
    decay, roll_share, freq, roll_freq = [], [], [], []
    for w in omega:
        r = fb.multiblade(case, omega=float(w))
        lag = [m for m in r.modes if m.name == "regressive lag"]
        roll = [m for m in r.modes if m.name == "roll"]
        assert len(lag) == 1 and len(roll) == 1
        decay.append(lag[0].decay)
        roll_share.append(lag[0].shares["roll"])
        freq.append(lag[0].frequency)
        roll_freq.append(roll[0].frequency)
    decay, roll_share = np.array(decay), np.array(roll_share)
    i = int(np.argmax(decay))
    # the least damping where the two frequencies meet (within the grid)
    gap = np.abs(np.array(freq) - np.array(roll_freq))
    assert abs(i - int(np.argmin(gap))) <= 1
    assert decay[i] > 0.0 > decay[0] and decay[-1] < 0.0   # air resonance at the crossing
    assert roll_share[i] > 5 * roll_share[-1] and roll_share[i] > 0.1
    # the body held: the isolated blade's lag decay rate, at every speed of the sweep
    for w in (omega[0], omega[i], omega[-1]):
        held = fb.multiblade(_held(case, 1e7), omega=float(w))
        lag = [m for m in held.modes if m.name == "regressive lag"][0]
        iso = fb.analyze(_isolated(case, omega=float(w)))
        s_lag = iso.exponents[iso.lag_mode()]
        assert abs(lag.decay - s_lag.real * w) < 1e-4 * abs(s_lag.real * w)
        assert lag.decay < 0


# ---------------------------------------------------------------------------------------
# API and bad input
# ---------------------------------------------------------------------------------------
def test_labels_layout_and_mistuned_blade():
    system = fb.build_rotor(fb.load_case("air_resonance"))
    assert system.labels[:6] == ("beta_1", "beta_2", "beta_3", "zeta_1", "zeta_2", "zeta_3")
    assert system.labels[6:10] == ("x_h", "y_h", "roll", "pitch")
    assert system.labels[10] == "beta_1'" and system.n == 20 and system.isotropic
    one_off = fb.build_rotor(fb.load_case("air_resonance").with_(
        **{"blades.2.lag_damper.c": 0.0}))
    assert not one_off.isotropic
    assert one_off._rotor.blades[1].blade.lag_damper.E == 0.0
    assert one_off._rotor.blades[0].blade.lag_damper.E > 0.0


def test_identical_blades_are_assembled_together_bit_for_bit():
    """Blades with the same data are evaluated in one ``_terms`` call on all their
    azimuths: every array of ``_terms`` has the samples on axis 0, so each sample gets the
    same operations as in one call a blade (bit for bit on this machine; the check allows
    a few ulps, since a vectorized sin/cos may treat an array's tail elements apart), for
    an isotropic rotor in forward flight (reversed flow on some blades and not others at
    the same instant) and for a rotor with one blade apart (two groups)."""
    from floquet_blade.rotor import air_resonance as ar

    psi = np.linspace(0.0, TWO_PI, 29)
    cases = [fb.load_case("air_resonance").with_(mu=0.35),
             fb.load_case("air_resonance").with_(**{"blades.2.lag_damper.c": 0.0})]
    for case in cases:
        rot = fb.build_rotor(case)._rotor
        nb = rot.nb
        got = list(rot._blade_terms(psi))
        by_blade = {k: t for k, _, t in got}
        assert sorted(by_blade) == list(range(nb))
        for k0, bd in enumerate(rot.blades):
            want = ar._terms(rot, bd, psi + TWO_PI * k0 / nb)
            for key, v in want.items():
                np.testing.assert_allclose(by_blade[k0][key], v, rtol=1e-14,
                                           atol=1e-14 * max(np.abs(v).max(), 1.0),
                                           err_msg=f"{case.name} {k0} {key}")
    # premises: reversed flow crosses the root in the first case; in the second the blade
    # apart is its own group
    assert fb.build_rotor(cases[0])._rotor.edges()
    rot = fb.build_rotor(cases[1])._rotor
    assert not ar._same(rot.blades[0], rot.blades[1]) and ar._same(rot.blades[0], rot.blades[2])


def test_bad_input_names_the_key():
    case = fb.load_case("air_resonance")
    with pytest.raises(CaseError) as err:
        case.with_(**{"model.air_resonance": "yes"})
    assert err.value.field == "model.air_resonance"
    with pytest.raises(CaseError) as err:             # no [hub]
        dataclasses.replace(case, hub=None)
    assert err.value.field == "model.air_resonance" and "[hub]" in str(err.value)


def test_air_resonance_needs_aerodynamics():
    with pytest.raises(CaseError) as err:
        fb.build_rotor(fb.load_case("hammond1974").with_(**{"model.air_resonance": True}))
    assert err.value.field == "aero.rho"
    assert "air_resonance" in str(err.value)


def test_stability_map_builds_each_point():
    """A map over rotor speed and lag damper (each point trimmed and built on its own):
    Floquet at every point agrees with the multiblade eigenvalues' largest real part."""
    case = fb.load_case("air_resonance")
    m = fb.stability_map(case, omega=np.array([45.0, 61.0]),
                         **{"lag_damper.c": np.array([0.0135])})
    got = np.asarray(m.max_real_exponent).ravel()
    want = [max(s.real for s in fb.multiblade(case, omega=w).exponents) for w in (45.0, 61.0)]
    assert np.allclose(got, want, rtol=1e-6, atol=1e-9)
    assert got[0] < 0 < got[1]                          # air resonance at 61 rad/s


def test_coleman_command(tmp_path, capsys):
    from floquet_blade.cli import main

    assert main(["coleman", "air_resonance", "--omega", "55:67:5", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "regressive lag" in out and "unstable rotor speeds: 5" in out
    assert (tmp_path / "air_resonance-coleman.png").exists()
    assert main(["coleman", "air_resonance", "--omega", "60:61:2",
                 "--set", "model.air_resonance=maybe"]) == 2
    assert "model.air_resonance" in capsys.readouterr().err


def test_map_plot_says_why_deutsch_is_not_drawn():
    case = fb.load_case("air_resonance")
    m = fb.stability_map(case, omega=np.array([55.0, 65.0]),
                         **{"lag_damper.c": np.array([0.0135, 0.05])})
    fig = m.plot("max_real_exponent")
    texts = [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
    assert any("not air resonance" in t for t in texts)
