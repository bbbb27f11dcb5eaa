"""Periodic solutions of a linear forced system by Fourier collocation: one job, the linear
solve of the elastic lag blade's equilibrium (:mod:`.elastic_lag`, ``docs/lag.md``).

The equations at ``N`` equally spaced azimuths ``psi_k = 2 pi k / N`` (``N`` even), with
``D`` the Fourier spectral differentiation matrix (Trefethen, *Spectral Methods in
MATLAB*, ch. 3: ``D_jk = (-1)^(j-k) cot((j-k) pi / N) / 2``),

    Omega^2 M (D^2 q)_k + Omega C_k (D q)_k + K_k q_k + phi (c . a_k) = Q_k
    Omega (D a)_k - A_d a_k - b (phi . q_k) = 0

(``q`` the ``n`` generalized coordinates, ``a`` the lag damper's ``nd`` internal states,
``A_d, b, c`` its law, ``phi`` the hinge angle's row of the coordinates). ``D`` is
diagonal in the discrete Fourier basis: ``i m`` on harmonic ``m`` for ``|m| < N / 2`` and
0 on the Nyquist harmonic, so ``D y`` is an FFT, a product and an inverse FFT.

:func:`solve_periodic` solves the ``N (n + nd)`` equations without forming them, by GMRES
(:func:`scipy.sparse.linalg.gmres`) preconditioned with the same equations at the mean
coefficients ``C_bar, K_bar`` -- one ``(n + nd)`` square block a harmonic, inverted once --
and checks the true residual; where GMRES does not get there (coefficients that vary far
from their mean) it forms the dense matrix and solves it with LAPACK, as for small ``N``.
Cost at ``N = 512``, ``n = 4`` (CH-34 with a lag mode, ``mu = 0.3``): about 3 ms against
the dense solve's 96 ms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Damper", "solve_periodic", "diff_matrix", "derivative"]

#: below this many unknowns the dense matrix and LAPACK's solve are cheaper than GMRES
DENSE_BELOW = 600
#: GMRES: the relative residual asked for (below what round-off lets the equations reach:
#: ``D^2`` amplifies it by up to ``(N / 2)^2``, so the dense solve's own residual is 3e-13 to
#: 5e-12 at ``N = 128 .. 512``; GMRES runs until its preconditioned residual stagnates), and
#: the largest true residual accepted before the dense fall-back
GMRES_RTOL = 1e-13
ACCEPT = 1e-10
#: Krylov vectors before a restart, and restarts
RESTART = 60
MAX_RESTARTS = 3


@dataclass(frozen=True)
class Damper:
    """The lag damper's internal states in the collocation equations: ``A`` (nd, nd),
    ``b`` and ``c`` (nd,) of ``Omega a' = A a + b (phi . q)``, the moment ``c . a`` on the
    coordinates along ``phi`` (n,)."""

    A: np.ndarray
    b: np.ndarray
    c: np.ndarray
    phi: np.ndarray


def diff_matrix(N: int) -> np.ndarray:
    """Fourier spectral differentiation on ``N`` (even) equally spaced points of
    ``[0, 2 pi)``: ``D_jk = (-1)^(j-k) cot((j-k) pi / N) / 2``."""
    j = np.arange(N)
    d = j[:, None] - j[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        D = 0.5 * (-1.0) ** d / np.tan(d * np.pi / N)
    D[d == 0] = 0.0
    return D


def _symbol(N: int) -> np.ndarray:
    """``D``'s eigenvalue on the harmonics ``0 .. N/2`` of :func:`numpy.fft.rfft`."""
    d = 1j * np.arange(N // 2 + 1, dtype=float)
    d[-1] = 0.0                                   # the Nyquist harmonic (N even)
    return d


def derivative(y: np.ndarray, d: np.ndarray | None = None) -> np.ndarray:
    """``D y`` along axis 0 of ``y`` (``(N, ...)``, ``N`` even) by FFT."""
    N = y.shape[0]
    d = _symbol(N) if d is None else d
    shape = (-1,) + (1,) * (y.ndim - 1)
    return np.fft.irfft(np.fft.rfft(y, axis=0) * d.reshape(shape), n=N, axis=0)


def solve_periodic(C: np.ndarray, K: np.ndarray, M: np.ndarray, Q: np.ndarray, omega: float,
                   damper: Damper | None = None) -> tuple[np.ndarray, float, str]:
    """The collocation equations' solution (module notes).

    Parameters
    ----------
    C, K : (N, n, n)
        The damping and stiffness at the azimuths ``2 pi k / N``.
    M : (n, n)
        The (constant) mass.
    Q : (N, n)
        The load at the azimuths.
    omega : float
        The rotor speed (time in seconds, derivatives in azimuth).
    damper : Damper, optional
        The lag damper's states.

    Returns
    -------
    x : (N, n + nd)
        ``[q, a]`` at the azimuths.
    residual : float
        ``||r|| / ||Q||`` of the equations at ``x`` (2-norm).
    how : str
        ``"gmres"`` or ``"dense"``.

    Raises
    ------
    numpy.linalg.LinAlgError
        The equations are singular to working precision (LAPACK's condition estimate in
        the dense solve).

    Examples
    --------
    A damped oscillator forced at 1/rev, ``q'' + 0.2 q' + 4 q = cos psi`` (``omega = 1``):
    ``q = Re(e^(i psi) / (3 + 0.2 i))``.

    >>> import numpy as np
    >>> N = 16
    >>> psi = 2 * np.pi * np.arange(N) / N
    >>> x, res, how = solve_periodic(np.full((N, 1, 1), 0.2), np.full((N, 1, 1), 4.0),
    ...                              np.eye(1), np.cos(psi)[:, None], 1.0)
    >>> bool(np.allclose(x[:, 0], (np.exp(1j * psi) / (3 + 0.2j)).real, atol=1e-14)), how
    (True, 'dense')
    """
    C, K, M, Q = (np.asarray(a, dtype=float) for a in (C, K, M, Q))
    N, n = Q.shape
    nd = 0 if damper is None else len(damper.c)
    S = n + nd
    b = np.zeros((N, S))
    b[:, :n] = Q
    bnorm = max(float(np.linalg.norm(Q)), 1e-300)
    d = _symbol(N)

    def apply(x):
        X = x.reshape(N, S)
        q = X[:, :n]
        dq = derivative(q, d)
        r = np.empty((N, S))
        r[:, :n] = (omega ** 2 * derivative(dq, d) @ M.T + omega * np.einsum("kij,kj->ki", C, dq)
                    + np.einsum("kij,kj->ki", K, q))
        if nd:
            a = X[:, n:]
            r[:, :n] += (a @ damper.c)[:, None] * damper.phi[None, :]
            r[:, n:] = (omega * derivative(a, d) - a @ damper.A.T
                        - (q @ damper.phi)[:, None] * damper.b[None, :])
        return r.ravel()

    if N * S >= DENSE_BELOW:
        x = _gmres(apply, b, C, K, M, omega, damper, d, N, n, S)
        if x is not None:
            res = float(np.linalg.norm(apply(x) - b.ravel())) / bnorm
            if res <= ACCEPT:
                return x.reshape(N, S), res, "gmres"
    A = _dense(C, K, M, omega, damper, N, n, S)
    x = _lapack_solve(A, b.ravel())
    res = float(np.linalg.norm(A @ x - b.ravel())) / bnorm
    return x.reshape(N, S), res, "dense"


def _lapack_solve(A, b):
    """``A^-1 b`` by LU; a matrix singular to working precision (LAPACK's reciprocal
    condition estimate below machine epsilon) raises instead of returning noise."""
    import warnings

    import scipy.linalg as sl

    with warnings.catch_warnings():
        warnings.simplefilter("error", sl.LinAlgWarning)
        try:
            x = sl.solve(A, b)
        except sl.LinAlgWarning as exc:
            raise np.linalg.LinAlgError(f"singular collocation equations ({exc})") from None
    if not np.all(np.isfinite(x)):
        raise np.linalg.LinAlgError("singular collocation equations")
    return x


def _gmres(apply, b, C, K, M, omega, damper, d, N, n, S):
    """GMRES on the equations, preconditioned by their mean-coefficient form (each
    harmonic's block inverted once); None if it does not converge."""
    from scipy.sparse.linalg import LinearOperator, gmres

    Cm, Km = C.mean(axis=0), K.mean(axis=0)
    P = np.zeros((d.size, S, S), dtype=complex)
    P[:, :n, :n] = (omega ** 2 * (d * d)[:, None, None] * M + omega * d[:, None, None] * Cm
                    + Km)
    if S > n:
        P[:, :n, n:] = np.outer(damper.phi, damper.c)
        P[:, n:, :n] = -np.outer(damper.b, damper.phi)
        P[:, n:, n:] = omega * d[:, None, None] * np.eye(S - n) - damper.A
    try:
        Pinv = np.linalg.inv(P)
    except np.linalg.LinAlgError:
        return None

    def precondition(r):
        R = np.fft.rfft(r.reshape(N, S), axis=0)
        return np.fft.irfft(np.einsum("kij,kj->ki", Pinv, R), n=N, axis=0).ravel()

    size = N * S
    A = LinearOperator((size, size), matvec=apply, dtype=float)
    Mop = LinearOperator((size, size), matvec=precondition, dtype=float)
    # ``info`` says whether GMRES_RTOL was reached, which round-off may forbid: the caller
    # judges the true residual
    x, _info = gmres(A, b.ravel(), M=Mop, rtol=GMRES_RTOL, atol=0.0, restart=RESTART,
                     maxiter=MAX_RESTARTS)
    return x if np.all(np.isfinite(x)) else None


def _dense(C, K, M, omega, damper, N, n, S):
    """The equations as one dense ``(N S, N S)`` matrix (unknowns ``[q_k, a_k]`` by
    azimuth)."""
    Dm = diff_matrix(N)
    qi = (np.arange(N)[:, None] * S + np.arange(n)).ravel()
    # (blockdiag(C_k) kron(D, I))[k i, l j] = C_k[i, j] D[k, l]
    Aqq = omega * np.einsum("kij,kl->kilj", C, Dm).reshape(N * n, N * n)
    Aqq += omega ** 2 * np.kron(Dm @ Dm, M)
    for k in range(N):
        Aqq[k * n:(k + 1) * n, k * n:(k + 1) * n] += K[k]
    if S == n:
        return Aqq
    nd = S - n
    A = np.zeros((N * S, N * S))
    A[np.ix_(qi, qi)] = Aqq
    ai = (np.arange(N)[:, None] * S + n + np.arange(nd)).ravel()
    A[np.ix_(qi, ai)] = np.kron(np.eye(N), np.outer(damper.phi, damper.c))
    A[np.ix_(ai, ai)] = omega * np.kron(Dm, np.eye(nd)) - np.kron(np.eye(N), damper.A)
    A[np.ix_(ai, qi)] = -np.kron(np.eye(N), np.outer(damper.b, damper.phi))
    return A
