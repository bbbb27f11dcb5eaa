"""Helpers of the sympy Lagrangian checks (``test_hub_terms.py``, ``test_air_resonance.py``)."""


def total_derivative(f, t, Q0, Q1, Q2):
    """``df/dt`` of an expression in ``t``, coordinates ``Q0``, their rates ``Q1`` and
    accelerations ``Q2`` (symbols, ``dQ0/dt = Q1``, ``dQ1/dt = Q2``)."""
    out = f.diff(t)
    for q0, q1, q2 in zip(Q0, Q1, Q2):
        out += f.diff(q0) * q1 + f.diff(q1) * q2
    return out
