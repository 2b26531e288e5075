r"""The observer's line of motion and its frame.

Sec. III.A of the paper puts the observer on the z axis, :math:`r = r k`
with :math:`k = [0, 0, 1]^T`, "without loss of generality".  A :class:`Line`
is any line in the world frame, given by an origin :math:`o` and a direction;
everything else in :mod:`viewinv.numeric` works in the *line frame*, where the
line is the z axis and :math:`o` is the origin, so the paper's formulas apply
unchanged.  The observer's position along the line is the scalar :math:`s`,
the signed distance from :math:`o` along the unit direction :math:`k`:

.. math::

    r(s) = o + s\,k  \quad\text{(world frame)},\qquad
    r(s) = [0, 0, s]^T  \quad\text{(line frame)}.

Why this frame.  The rotation :math:`R` (rows :math:`e_1, e_2, k`) is the
orthonormal basis of Duff et al., "Building an Orthonormal Basis, Revisited"
(JCGT 6(1), 2017): branch-free, accurate to a few ulp, and exactly the
identity for :math:`k = [0, 0, 1]^T`, so that on the z axis the line frame is
the world frame bit for bit and the clocking angle of Eq. (24) is measured
from the world x axis as in the paper.  For other lines the angle is measured
from :math:`e_1`; the choice is a convention shared by the catalog and the
bearing side, which is all an invariant needs.

Units: metres (or any consistent length) for positions, unitless directions.
"""

from dataclasses import dataclass, field

import numpy as np

from viewinv.errors import ViewinvError

from ._validate import (
    as_vectors,
    coerce_real,
    coerce_vectors,
    direction_problem,
    format_vector,
    readonly,
    refuse,
)

__all__ = ["Z_AXIS", "Line", "as_line", "orthonormal_basis"]


def orthonormal_basis(n) -> tuple[np.ndarray, np.ndarray]:
    r"""Two unit vectors completing unit vectors ``n`` to right-handed frames.

    Duff et al. (2017), Listing 3: with :math:`\sigma = \operatorname{sign}(n_z)`,
    :math:`a = -1/(\sigma + n_z)`, :math:`b = n_x n_y a`,

    .. math::

        e_1 = [1 + \sigma n_x^2 a,\; \sigma b,\; -\sigma n_x]^T, \qquad
        e_2 = [b,\; \sigma + n_y^2 a,\; -n_y]^T,

    so that :math:`(e_1, e_2, n)` is a rotation's rows and :math:`e_1 \times e_2 = n`.

    Parameters
    ----------
    n : array_like, shape (..., 3)
        Unit vectors (not checked; the caller normalises).

    Returns
    -------
    e1, e2 : numpy.ndarray, shape (..., 3)

    Examples
    --------
    >>> e1, e2 = orthonormal_basis([0.0, 0.0, 1.0])
    >>> bool((e1 == [1, 0, 0]).all() and (e2 == [0, 1, 0]).all())
    True
    >>> e1, e2 = orthonormal_basis([0.0, 0.0, -1.0])
    >>> bool((e1 == [1, 0, 0]).all() and (e2 == [0, -1, 0]).all())
    True
    """
    n = coerce_vectors(n, "n")
    nx, ny, nz = n[..., 0], n[..., 1], n[..., 2]
    sigma = np.copysign(1.0, nz)
    a = -1.0 / (sigma + nz)
    b = nx * ny * a
    e1 = np.stack([1.0 + sigma * nx * nx * a, sigma * b, -sigma * nx], axis=-1)
    e2 = np.stack([b, sigma + ny * ny * a, -ny], axis=-1)
    return e1, e2


def _unit(direction: np.ndarray) -> np.ndarray:
    """``direction / |direction|``, scaled first so that tiny or huge inputs survive."""
    m = np.max(np.abs(direction))
    scaled = direction / m
    return scaled / np.sqrt(scaled @ scaled)


@dataclass(frozen=True, eq=False, repr=False)
class Line:
    """A line of observer motion, :math:`r(s) = o + s k`.

    Parameters
    ----------
    origin : array_like, shape (3,)
        The point :math:`o` with :math:`s = 0`, world frame, metres.
    direction : array_like, shape (3,)
        Direction of increasing :math:`s`, any non-zero length; stored as the
        unit vector :math:`k`.

    Attributes
    ----------
    rotation : numpy.ndarray, shape (3, 3)
        :math:`R`, rows :math:`e_1, e_2, k`: world-frame vectors to line frame
        (:func:`orthonormal_basis`).

    Raises
    ------
    viewinv.errors.ViewinvError
        Origin or direction not a finite 3-vector, or a zero direction.

    Examples
    --------
    >>> line = Line(origin=[1, 0, 0], direction=[0, 2, 0])
    >>> line.direction.tolist()
    [0.0, 1.0, 0.0]
    >>> line.point_at(3.0).tolist()
    [1.0, 3.0, 0.0]
    >>> line.to_line_frame([1.0, 3.0, 0.0]).tolist()
    [0.0, 0.0, 3.0]
    >>> Line([0, 0, 0], [0, 0, 0])
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: line direction must be non-zero, got [0, 0, 0]
    """

    origin: np.ndarray
    direction: np.ndarray
    rotation: np.ndarray = field(init=False)
    _is_z_axis: bool = field(init=False)
    _is_along_z: bool = field(init=False)

    def __post_init__(self) -> None:
        origin = _as_line_vector(self.origin, "origin")
        direction = _as_line_vector(self.direction, "direction")
        refuse("line direction", direction_problem(direction))
        k = _unit(direction)
        e1, e2 = orthonormal_basis(k)
        object.__setattr__(self, "origin", readonly(origin, np.float64))
        object.__setattr__(self, "direction", readonly(k, np.float64))
        object.__setattr__(self, "rotation", readonly(np.stack([e1, e2, k]), np.float64))
        along_z = bool(k[0] == 0 and k[1] == 0 and k[2] == 1)
        object.__setattr__(self, "_is_along_z", along_z)
        object.__setattr__(self, "_is_z_axis", along_z and not (origin != 0).any())

    def __repr__(self) -> str:
        return (
            f"Line(origin={format_vector(self.origin)}, direction={format_vector(self.direction)})"
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Line):
            return NotImplemented
        return bool(
            np.array_equal(self.origin, other.origin)
            and np.array_equal(self.direction, other.direction)
        )

    def __hash__(self) -> int:
        return hash((tuple(self.origin.tolist()), tuple(self.direction.tolist())))

    @property
    def is_z_axis(self) -> bool:
        """True when the line is exactly the z axis, so the line frame is the world frame."""
        return self._is_z_axis

    @property
    def is_along_z(self) -> bool:
        """True when the direction is exactly :math:`[0, 0, 1]^T` (any origin)."""
        return self._is_along_z

    def point_at(self, s) -> np.ndarray:
        """World-frame observer position :math:`r(s) = o + s k`.

        Parameters
        ----------
        s : array_like, shape (...)
            Positions along the line, metres.

        Returns
        -------
        numpy.ndarray, shape (..., 3)
        """
        s = coerce_real(s, "s")
        return self.origin + s[..., np.newaxis] * self.direction

    def position_of(self, points) -> np.ndarray:
        """Position :math:`s = k^T (p - o)` of the foot of the perpendicular from each point.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            World-frame points, metres.

        Returns
        -------
        numpy.ndarray, shape (...)
        """
        p = as_vectors(points, "points", allow_zero=True)
        return (p - self.origin) @ self.direction

    def distance(self, points) -> np.ndarray:
        r"""Distance :math:`\rho = \lVert k \times (p - o) \rVert` of each point from the line.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            World-frame points, metres.

        Returns
        -------
        numpy.ndarray, shape (...)
        """
        q = self.to_line_frame(points)
        return np.hypot(q[..., 0], q[..., 1])

    def to_line_frame(self, points) -> np.ndarray:
        """World-frame points to line-frame coordinates, :math:`R (p - o)`.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            World-frame points, metres.

        Returns
        -------
        numpy.ndarray, shape (..., 3)
            The observer at :math:`s` maps to :math:`[0, 0, s]^T`.
        """
        p = as_vectors(points, "points", allow_zero=True)
        if self.is_z_axis:
            return p.copy()
        return (p - self.origin) @ self.rotation.T

    def from_line_frame(self, points) -> np.ndarray:
        """Line-frame coordinates back to world-frame points, :math:`R^T q + o`.

        Parameters
        ----------
        points : array_like, shape (..., 3)
            Line-frame coordinates, metres.

        Returns
        -------
        numpy.ndarray, shape (..., 3)
        """
        q = as_vectors(points, "points", allow_zero=True)
        if self.is_z_axis:
            return q.copy()
        return q @ self.rotation + self.origin

    def vectors_to_line_frame(self, vectors) -> np.ndarray:
        """Rotate world-frame directions (bearings) into the line frame, :math:`R v`.

        Parameters
        ----------
        vectors : array_like, shape (..., 3)
            World-frame directions, any scale.

        Returns
        -------
        numpy.ndarray, shape (..., 3)
        """
        v = as_vectors(vectors, "vectors", allow_zero=True)
        if self.is_along_z:
            return v.copy()
        return v @ self.rotation.T

    def vectors_from_line_frame(self, vectors) -> np.ndarray:
        """Rotate line-frame directions back to the world frame, :math:`R^T v`.

        Parameters
        ----------
        vectors : array_like, shape (..., 3)
            Line-frame directions, any scale.

        Returns
        -------
        numpy.ndarray, shape (..., 3)
        """
        v = as_vectors(vectors, "vectors", allow_zero=True)
        if self.is_along_z:
            return v.copy()
        return v @ self.rotation


def _as_line_vector(a, what: str) -> np.ndarray:
    v = coerce_vectors(a, f"line {what}")
    if v.shape != (3,):
        raise ViewinvError(f"line {what} must have shape (3,), got shape {v.shape}")
    if not np.isfinite(v).all():
        raise ViewinvError(f"line {what} must be finite, got {format_vector(v)}")
    return v


def as_line(value, name: str = "line") -> Line:
    """``value`` if it is a :class:`Line`, or a ViewinvError naming the argument.

    Examples
    --------
    >>> as_line("z")
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: line must be a viewinv Line, got str
    """
    if not isinstance(value, Line):
        raise ViewinvError(f"{name} must be a viewinv Line, got {type(value).__name__}")
    return value


Z_AXIS = Line(origin=(0.0, 0.0, 0.0), direction=(0.0, 0.0, 1.0))
"""The paper's line of motion (Sec. III.A): the world z axis through the origin."""
