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

__all__ = [
    "ATTITUDE_ATOL",
    "CALIBRATION_SCALE_TOL",
    "DLT_DENOMINATOR_RTOL",
    "GN_MAX_ITERATIONS",
    "GN_STEP_FLOOR",
    "GN_STEP_TOL",
    "ON_LINE_SIN",
    "Z_AXIS",
    "Line",
    "PositionEstimate",
    "angle_difference",
    "bearing2invariant",
    "bearing2pixel",
    "catalog2invariant",
    "dlt_position",
    "invariant_sigma",
    "orthonormal_basis",
    "pixel2bearing",
    "pixel2invariant",
    "position_crb",
    "refine_position",
    "validate_attitude",
    "validate_calibration",
]
