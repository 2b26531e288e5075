"""Numeric core: camera model, line frame, clocking-angle invariant, position along the line.

Pure numpy functions on ``(..., 3)`` arrays; equation numbers refer to McKee,
Derksen and Christian (JGCD 2022).  Units: radians, metres (or any consistent
length), pixels; vectors are in the world frame unless a name says otherwise.
"""

from .camera import (
    ATTITUDE_ATOL,
    CALIBRATION_SCALE_TOL,
    bearing2pixel,
    pixel2bearing,
    validate_attitude,
    validate_calibration,
)
from .exclusion import OutlierTest, outlier_test
from .identify import (
    DEFAULT_BEARING_SIGMA,
    DEFAULT_MAX_FALSE_MATCH,
    GATE_SIGMAS,
    INDEX_KINDS,
    MAX_WINDOW_CANDIDATES,
    VERDICTS,
    Catalog,
    Hypothesis,
    Identification,
    identify_and_locate,
    invariant_windows,
    prepare_catalog,
)
from .index import (
    MAX_BOUND_PERIODS,
    TWO_PI,
    BruteForceIndex,
    CircularIndex,
    KVectorIndex,
    RangeQueryResult,
    brute_force_query,
    wrap_interval,
)
from .invariant import (
    ON_LINE_SIN,
    angle_difference,
    bearing2invariant,
    catalog2invariant,
    invariant_sigma,
    pixel2invariant,
)
from .line import Z_AXIS, Line, orthonormal_basis
from .position import (
    DLT_DENOMINATOR_RTOL,
    GN_MAX_ITERATIONS,
    GN_STEP_FLOOR,
    GN_STEP_TOL,
    PositionEstimate,
    dlt_position,
    position_crb,
    refine_position,
)
from .verdict import (
    DEFAULT_FIT_SIGNIFICANCE,
    DEFAULT_MIN_LIKELIHOOD_RATIO,
    FitTest,
    chi_square_survival,
    fit_test,
)

__all__ = [
    "ATTITUDE_ATOL",
    "CALIBRATION_SCALE_TOL",
    "DEFAULT_BEARING_SIGMA",
    "DEFAULT_FIT_SIGNIFICANCE",
    "DEFAULT_MAX_FALSE_MATCH",
    "DEFAULT_MIN_LIKELIHOOD_RATIO",
    "DLT_DENOMINATOR_RTOL",
    "GATE_SIGMAS",
    "GN_MAX_ITERATIONS",
    "GN_STEP_FLOOR",
    "GN_STEP_TOL",
    "INDEX_KINDS",
    "MAX_BOUND_PERIODS",
    "MAX_WINDOW_CANDIDATES",
    "ON_LINE_SIN",
    "TWO_PI",
    "VERDICTS",
    "Z_AXIS",
    "BruteForceIndex",
    "Catalog",
    "CircularIndex",
    "FitTest",
    "Hypothesis",
    "Identification",
    "KVectorIndex",
    "Line",
    "OutlierTest",
    "PositionEstimate",
    "RangeQueryResult",
    "angle_difference",
    "bearing2invariant",
    "bearing2pixel",
    "brute_force_query",
    "catalog2invariant",
    "chi_square_survival",
    "dlt_position",
    "fit_test",
    "identify_and_locate",
    "invariant_sigma",
    "invariant_windows",
    "orthonormal_basis",
    "outlier_test",
    "pixel2bearing",
    "pixel2invariant",
    "position_crb",
    "prepare_catalog",
    "refine_position",
    "validate_attitude",
    "validate_calibration",
    "wrap_interval",
]
