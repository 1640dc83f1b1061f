import os

import numpy as np
import pytest

os.environ.setdefault("FLYINGBELT_QUICK", "1")
os.environ.setdefault("MPLBACKEND", "Agg")

from flyingbelt import load_belt


@pytest.fixture(scope="session")
def paper():
    return load_belt()


@pytest.fixture(scope="session")
def paper_linear(paper):
    from flyingbelt.model.linear import linearize

    return linearize(paper)


@pytest.fixture(autouse=True)
def _numpy_errors_raise():
    """Fail on silent floating-point trouble inside the package, and restore the state."""
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)
