"""Hypothesis strategies shared by the numeric tests.

Imported as ``from strategies import ...``: pytest (rootdir, prepend import
mode) puts tests/ on ``sys.path`` for the test modules in it.
"""

import functools

import numpy as np
from hypothesis import strategies as st

from viewinv.numeric import Z_AXIS, Line

finite = functools.partial(st.floats, allow_nan=False, allow_infinity=False)
unit_vectors = (
    st.tuples(finite(-1, 1), finite(-1, 1), finite(-1, 1))
    .filter(lambda v: np.linalg.norm(v) > 0.1)
    .map(lambda v: np.array(v) / np.linalg.norm(v))
)
lines = st.builds(
    Line, st.tuples(finite(-100, 100), finite(-100, 100), finite(-100, 100)), unit_vectors
) | st.just(Z_AXIS)


def calibration_matrices(focal: tuple[float, float], skew: float):
    """Upper-triangular K: focal lengths in ``focal``, skew in +-``skew``, principal point in [0, 2000]."""
    return st.builds(
        lambda dx, dy, skew, up, vp: np.array([[dx, skew, up], [0.0, dy, vp], [0.0, 0.0, 1.0]]),
        finite(*focal),
        finite(*focal),
        finite(-skew, skew),
        finite(0, 2000),
        finite(0, 2000),
    )
