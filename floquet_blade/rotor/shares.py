"""Which structural coordinates a mode deforms: the bending / torsion energy shares."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .system import KINDS

__all__ = ["mode_kind_shares"]


def mode_kind_shares(vectors: np.ndarray, kinds: Sequence[str], M: np.ndarray, K: np.ndarray,
                     omega: float) -> np.ndarray:
    """Strain-energy share of bending and torsion in state vectors ``x = [q, dq/dpsi]``.

    The share of coordinate ``i`` is ``|K_ii| |q_i|^2`` (its structural strain energy
    scale), summed per kind and normalised. This names a mode after the structural
    coordinates it deforms: a torsion mode that drags a lot of flap *motion* along through
    the aerodynamic lift still stores most of its strain energy in twist. A vector without
    displacement (``q = 0``, relative to its own energy) is classified by its kinetic scale
    ``Omega^2 M_ii |dq_i/dpsi|^2``. Each vector is classified on its own.

    Parameters
    ----------
    vectors : ndarray ``(..., 2n)``
        State vectors (complex allowed).
    kinds : sequence of str
        Kind per generalized coordinate.
    M, K : ndarray ``(n, n)``
        Structural generalized mass and stiffness (physical time).
    omega : float
        Rotor speed (rad/s).

    Returns
    -------
    ndarray ``(..., 2)``: (bending, torsion) shares summing to 1; ``(..., 3)`` (bending,
    torsion, lag) when ``kinds`` holds ``"lag"``.

    Examples
    --------
    >>> mode_kind_shares(np.array([1.0, 1.0, 0.0, 0.0]), ("bending", "torsion"),
    ...                  np.eye(2), np.diag([1.0, 3.0]), 1.0)
    array([0.25, 0.75])
    """
    v = np.asarray(vectors)
    n = len(kinds)
    q, qd = v[..., :n], v[..., n:2 * n]
    Kd = np.abs(np.diag(np.asarray(K, float)))
    Md = np.abs(np.diag(np.asarray(M, float)))
    e = Kd * np.abs(q) ** 2
    ek = omega ** 2 * Md * np.abs(qd) ** 2
    scale = e.sum(axis=-1, keepdims=True) + ek.sum(axis=-1, keepdims=True)  # per vector
    none = e.sum(axis=-1, keepdims=True) <= 1e-14 * np.maximum(scale, 1e-300)
    e = np.where(none, ek, e)
    kinds = np.asarray(kinds)
    # (bending, torsion), and lag as a third column when the blade has lag coordinates
    names = KINDS if "lag" in kinds else KINDS[:2]
    out = np.stack([e[..., kinds == k].sum(axis=-1) for k in names], axis=-1)
    tot = out.sum(axis=-1, keepdims=True)
    return out / np.where(tot > 0, tot, 1.0)
