r"""Stars as 3-D points: positions from parallax, and the selection of a usable catalog (Sec. VI.C).

Inside the solar system stars are directions; on an interstellar trajectory
they are points, and the clocking angle of Eq. (24) and the DLT of Eq. (35)
apply to them as to any beacon.  This module turns a table of astrometry
(right ascension, declination, parallax) into positions in parsecs and
chooses which stars are fit to be catalog points.

A parallax :math:`\varpi` in milliarcseconds puts a star at

.. math::

    D = \frac{1000}{\varpi}\ \text{pc}, \qquad
    p = D\,[\cos\delta\cos\alpha,\; \cos\delta\sin\alpha,\; \sin\delta]^T

in the ICRS (equatorial) frame centred on the solar-system barycentre.  The
formula only makes sense for a parallax that is positive and large against
its error: a non-positive parallax has no distance at all, and one of
signal-to-noise :math:`\varpi/\sigma_\varpi < 5` has a distance uncertain by
more than 20 %, so a catalog built from it would place the point almost
anywhere along its line of sight.  :func:`select_stars` drops such stars,
*counting* how many went for each reason, instead of letting them become
points at infinity or at a wild distance.

The file format (the Hipparcos new reduction, ESA/van Leeuwen 2007, CDS
I/311) is read at the edge, by :mod:`viewinv.applications.hipparcos`; everything here is
pure numpy.

Units: radians for angles, milliarcseconds (mas) for parallaxes, parsecs for
positions and distances, magnitudes for brightness.
"""

from dataclasses import dataclass, field

import numpy as np

from viewinv.errors import ViewinvError
from viewinv.numeric._validate import (
    as_real,
    broadcast_shape,
    coerce_real,
    first_bad_entry,
    readonly,
)

__all__ = [
    "DEFAULT_MIN_PARALLAX_SNR",
    "DROP_REASONS",
    "MAS_PARSEC",
    "StarCatalog",
    "StarTable",
    "parallax2position",
    "radec2unit",
    "select_stars",
]

MAS_PARSEC = 1000.0
r"""Distance in parsecs times parallax in milliarcseconds: :math:`D \varpi = 1000`."""

DEFAULT_MIN_PARALLAX_SNR = 5.0
r"""Default least :math:`\varpi / \sigma_\varpi`: distances good to about 20 % (one sigma)."""

DROP_REASONS = (
    "non-positive parallax",
    "parallax below the signal-to-noise cut",
    "fainter than the magnitude cut",
    "farther than the distance cut",
)
"""Why :func:`select_stars` drops a star, in the order the tests are applied.

A star is counted once, under the first reason that applies to it.
"""


def radec2unit(ra, dec) -> np.ndarray:
    r"""Unit vectors of right ascension and declination (ICRS, equatorial).

    .. math:: u = [\cos\delta\cos\alpha,\; \cos\delta\sin\alpha,\; \sin\delta]^T

    Parameters
    ----------
    ra, dec : array_like, shape (...)
        Right ascension :math:`\alpha` and declination :math:`\delta`, radians.

    Returns
    -------
    numpy.ndarray, shape (..., 3)

    Examples
    --------
    >>> radec2unit([0.0, np.pi / 2], [0.0, 0.0]).round(12).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    """
    a = coerce_real(ra, "ra")
    d = coerce_real(dec, "dec")
    shape = broadcast_shape(ra=a.shape, dec=d.shape)
    a, d = np.broadcast_to(a, shape), np.broadcast_to(d, shape)
    cd = np.cos(d)
    return np.stack([cd * np.cos(a), cd * np.sin(a), np.sin(d)], axis=-1)


def parallax2position(ra, dec, parallax) -> np.ndarray:
    r"""Barycentric positions of stars from their parallax, parsecs.

    .. math:: p = \frac{1000}{\varpi}\,[\cos\delta\cos\alpha,\; \cos\delta\sin\alpha,\; \sin\delta]^T

    Parameters
    ----------
    ra, dec : array_like, shape (...)
        Right ascension and declination, radians.
    parallax : array_like, shape (...)
        Parallax :math:`\varpi`, milliarcseconds; must be finite and positive.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Positions, parsecs.

    Raises
    ------
    viewinv.errors.ViewinvError
        A parallax that is not finite and positive: such a star has no
        distance; drop it first (:func:`select_stars`).

    Examples
    --------
    >>> parallax2position(0.0, 0.0, 768.0665).round(6).tolist()  # Proxima Cen's parallax
    [1.301971, 0.0, 0.0]
    >>> parallax2position([0.0], [0.0], [-1.2])
    Traceback (most recent call last):
    ...
    viewinv.errors.ViewinvError: parallax must be finite and positive (a star with no distance), got parallax[0] = -1.2 mas
    """
    plx = coerce_real(parallax, "parallax")
    bad = first_bad_entry(plx, np.isfinite(plx) & (plx > 0), "parallax")
    if bad is not None:
        raise ViewinvError(
            f"parallax must be finite and positive (a star with no distance), got {bad} mas"
        )
    return radec2unit(ra, dec) * (MAS_PARSEC / plx)[..., np.newaxis]


@dataclass(frozen=True, eq=False)
class StarTable:
    r"""Astrometry of a star catalog, one entry per star, as read (no star dropped).

    Attributes
    ----------
    hip : numpy.ndarray of int64, shape (N,)
        Catalog identifiers (Hipparcos numbers).
    ra, dec : numpy.ndarray, shape (N,)
        Right ascension and declination, ICRS, radians.
    parallax, parallax_error : numpy.ndarray, shape (N,)
        :math:`\varpi` and its formal error :math:`\sigma_\varpi`, mas.
    magnitude : numpy.ndarray, shape (N,)
        Apparent magnitude (Hipparcos :math:`H_p` for the Hipparcos catalog).
    source : str
        Where the table came from (a file path), for reports.
    """

    hip: np.ndarray
    ra: np.ndarray
    dec: np.ndarray
    parallax: np.ndarray
    parallax_error: np.ndarray
    magnitude: np.ndarray
    source: str = ""

    def __post_init__(self) -> None:
        n = None
        for name in ("hip", "ra", "dec", "parallax", "parallax_error", "magnitude"):
            a = _column(getattr(self, name), name)
            if a.ndim != 1:
                raise ViewinvError(f"star table column {name} must be 1-D, got shape {a.shape}")
            if n is None:
                n = a.shape[0]
            elif a.shape[0] != n:
                raise ViewinvError(
                    f"star table columns must have one length, got {name} of {a.shape[0]} "
                    f"against {n}"
                )
            object.__setattr__(self, name, a)

    def __len__(self) -> int:
        return int(self.hip.shape[0])


def _column(values, name: str) -> np.ndarray:
    """A read-only copy of star table column ``name``: int64 identifiers or float64 numbers."""
    what = f"star table column {name}"
    if name != "hip":
        return readonly(coerce_real(values, what))
    a = np.asarray(values)
    if a.size and a.dtype.kind not in "iu":
        raise ViewinvError(f"{what} must be an array of integers, got dtype {a.dtype}")
    return readonly(a, np.int64)


@dataclass(frozen=True, eq=False)
class StarCatalog:
    r"""Stars fit to be catalog points: positions from good parallaxes, and what was dropped.

    Attributes
    ----------
    hip : numpy.ndarray of int64, shape (N,)
        Identifiers of the kept stars.
    positions : numpy.ndarray, shape (N, 3)
        Barycentric ICRS positions, parsecs (:func:`parallax2position`).
    magnitude : numpy.ndarray, shape (N,)
        Apparent magnitudes.
    distance : numpy.ndarray, shape (N,)
        :math:`1000/\varpi`, parsecs.
    n_input : int
        Stars in the table before selection.
    dropped : dict of str to int
        How many stars each reason of :data:`DROP_REASONS` removed (every
        reason listed, zeros included); ``n_input == len(self) + sum(dropped.values())``.
    cuts : dict of str to float or None
        The thresholds used (``min_parallax_snr``, ``max_magnitude``,
        ``max_distance``).
    """

    hip: np.ndarray
    positions: np.ndarray
    magnitude: np.ndarray
    distance: np.ndarray
    n_input: int
    dropped: dict = field(default_factory=dict)
    cuts: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.hip.shape[0])

    @property
    def n_dropped(self) -> int:
        """Stars dropped for any reason."""
        return int(sum(self.dropped.values()))

    def brighter_than(self, max_magnitude: float) -> "StarCatalog":
        """The sub-catalog of stars with magnitude at most ``max_magnitude``.

        The extra stars removed are added to the magnitude count of ``dropped``.
        """
        max_magnitude = as_real(max_magnitude, "max_magnitude")
        keep = self.magnitude <= max_magnitude
        dropped = dict(self.dropped)
        dropped[DROP_REASONS[2]] = dropped.get(DROP_REASONS[2], 0) + int((~keep).sum())
        cuts = dict(self.cuts)
        old = cuts.get("max_magnitude")
        cuts["max_magnitude"] = max_magnitude if old is None else min(old, max_magnitude)
        return StarCatalog(
            readonly(self.hip[keep]),
            readonly(self.positions[keep]),
            readonly(self.magnitude[keep]),
            readonly(self.distance[keep]),
            self.n_input,
            dropped,
            cuts,
        )

    def summary(self) -> str:
        """One line per reason: how many stars were kept and dropped, and why."""
        lines = [f"{self.n_input} stars read, {len(self)} kept"]
        lines += [f"  dropped {n:>6}: {reason}" for reason, n in self.dropped.items()]
        return "\n".join(lines)


def select_stars(
    table: StarTable,
    *,
    min_parallax_snr: float = DEFAULT_MIN_PARALLAX_SNR,
    max_magnitude: float | None = None,
    max_distance: float | None = None,
) -> StarCatalog:
    r"""Keep the stars whose parallax gives a usable 3-D position; count the rest.

    The tests, in the order of :data:`DROP_REASONS` (a star is counted under
    the first one it fails):

    1. :math:`\varpi > 0` (a non-positive parallax has no distance);
    2. :math:`\varpi / \sigma_\varpi \ge` ``min_parallax_snr``;
    3. magnitude :math:`\le` ``max_magnitude`` (if given);
    4. :math:`1000/\varpi \le` ``max_distance`` parsecs (if given).

    Parameters
    ----------
    table : StarTable
        The astrometry, e.g. from :func:`viewinv.applications.hipparcos.read_hip2`.
    min_parallax_snr : float
        Least accepted :math:`\varpi/\sigma_\varpi`, positive; default
        :data:`DEFAULT_MIN_PARALLAX_SNR`.
    max_magnitude : float, optional
        Faintest accepted apparent magnitude.
    max_distance : float, optional
        Farthest accepted distance, parsecs, positive.

    Returns
    -------
    StarCatalog

    Raises
    ------
    viewinv.errors.ViewinvError
        A threshold that is not a finite number of the right sign.

    Examples
    --------
    >>> t = StarTable(hip=[1, 2, 3, 4], ra=[0.0, 1.0, 2.0, 3.0], dec=[0.0, 0.1, 0.2, 0.3],
    ...               parallax=[100.0, -3.0, 2.0, 50.0], parallax_error=[1.0, 1.0, 1.0, 1.0],
    ...               magnitude=[5.0, 6.0, 7.0, 9.0])
    >>> cat = select_stars(t, max_magnitude=8.0)
    >>> cat.hip.tolist(), cat.distance.tolist()
    ([1], [10.0])
    >>> print(cat.summary())
    4 stars read, 1 kept
      dropped      1: non-positive parallax
      dropped      1: parallax below the signal-to-noise cut
      dropped      1: fainter than the magnitude cut
      dropped      0: farther than the distance cut
    """
    if not isinstance(table, StarTable):
        raise ViewinvError(f"table must be a StarTable, got {type(table).__name__}")
    snr_min = as_real(min_parallax_snr, "min_parallax_snr", positive=True)
    mag_max = None if max_magnitude is None else as_real(max_magnitude, "max_magnitude")
    dist_max = (
        None if max_distance is None else as_real(max_distance, "max_distance", positive=True)
    )
    plx, err = table.parallax, table.parallax_error
    with np.errstate(invalid="ignore", divide="ignore"):
        fails = [
            ~(plx > 0),
            ~(plx / err >= snr_min),
            np.zeros(len(table), bool) if mag_max is None else ~(table.magnitude <= mag_max),
            np.zeros(len(table), bool) if dist_max is None else ~(plx * dist_max >= MAS_PARSEC),
        ]
    dropped = {}
    gone = np.zeros(len(table), bool)
    for reason, fail in zip(DROP_REASONS, fails, strict=True):
        new = fail & ~gone
        dropped[reason] = int(new.sum())
        gone |= new
    keep = ~gone
    positions = parallax2position(table.ra[keep], table.dec[keep], plx[keep])
    return StarCatalog(
        hip=readonly(table.hip[keep]),
        positions=readonly(positions),
        magnitude=readonly(table.magnitude[keep]),
        distance=readonly(MAS_PARSEC / plx[keep]),
        n_input=len(table),
        dropped=dropped,
        cuts={
            "min_parallax_snr": snr_min,
            "max_magnitude": mag_max,
            "max_distance": dist_max,
        },
    )
