"""The tabulated shapes of ``LagAero`` (``shapes_at``, ``inner_at``) against interpolating
them directly: an exact identity (the nodes of every azimuth are found in the table by exact
equality; the split interval's nodes are interpolated), so the comparison is bitwise."""

import numpy as np

import floquet_blade as fb
from floquet_blade.aero.lag import LagAero, _inner_lag, _inner_table


def test_tables_equal_direct_interpolation_at_split_and_unsplit_nodes():
    case = fb.load_case("ch34_lag").with_(**{"flight.mu": 0.4})
    st = fb.generalized(case)
    la = LagAero(case, st)
    # azimuths on the advancing side (no split inside the span) and the retreating side
    # (the reversed-flow radius inside an interval), plus psi = 270 deg exactly
    psi = np.concatenate([np.linspace(0.0, 2.0 * np.pi, 29, endpoint=False), [1.5 * np.pi]])
    r, _ = la.nodes(psi)
    _, hit = la._lookup(r.ravel())
    assert hit.any() and not hit.all()           # both kinds of node are exercised
    sh = la.shapes_at(r)
    h, dh, th = (np.asarray(x, float) for x in st.shapes(r.ravel()))
    g, dg = (np.asarray(x, float) for x in st.lag_shapes(r.ravel()))
    for key, ref in zip(("h", "dh", "th", "g", "dg"), (h, dh, th, g, dg)):
        assert sh[key].shape == (la.n,) + r.shape
        np.testing.assert_array_equal(sh[key].reshape(la.n, -1), ref, err_msg=key)
    inner = la.inner_at(r)
    ref = _inner_lag(st, r.ravel(), _inner_table(st))
    np.testing.assert_array_equal(inner.reshape(la.n, la.n, -1), ref)
