"""Shared test settings: a non-interactive matplotlib backend, and every figure closed
after each test (plots are made by many tests; open figures would pile up)."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")
