r"""Simulated scenes for the paper's applications (Sec. VI): a catalog, an observer, noisy bearings.

Each simulator lays out a catalog of 3-D points, puts the observer
somewhere on its known line of motion, and returns what a calibrated
sensor of known attitude would measure there: unit bearings to the catalog
points it can see, perturbed by isotropic angular noise, mixed with a few
spurious detections (glints, other traffic, cosmic-ray hits), in random
order.  ``truth`` records which catalog point each bearing belongs to, so
that an identification can be scored.

* :func:`train_scene` (Sec. VI.A, Fig. 4): beacons on poles beside a straight
  track, at heights chosen by :func:`train_beacons` so that no two share a
  clocking angle.
* :func:`runway_scene` (Sec. VI.B, Fig. 5): runway edge lights, which lie on
  two lines parallel to the runway and therefore share two clocking angles,
  and a few beacons off those planes (:func:`runway_beacons`).
* :func:`interstellar_scene` (Sec. VI.C, Fig. 6): real stars
  (:class:`~viewinv.applications.stars.StarCatalog`) seen from a probe on a straight
  line out of the solar system.

Noise model, shared with :mod:`viewinv.numeric.position`: a true unit
bearing :math:`u` is moved along the great circle towards a random tangent
direction by an angle whose two tangent-plane components are independent
normal variables of standard deviation :math:`\sigma` (radians),
:func:`perturb_bearings`.

Units: metres for the train and the runway, parsecs for the stars; radians.
Frames: world frame x east, y north, z up for the train and the runway;
ICRS (equatorial) for the stars.
"""

from dataclasses import dataclass

import numpy as np

from viewinv.errors import ViewinvError
from viewinv.numeric._validate import (
    as_generator,
    as_integer,
    as_interval,
    as_pair,
    as_real,
    as_seed,
    as_vectors,
    as_weights,
    coerce_real,
)
from viewinv.numeric.invariant import catalog2invariant
from viewinv.numeric.line import Line, orthonormal_basis

from .stars import StarCatalog, radec2unit

__all__ = [
    "AU_PER_PARSEC",
    "VOYAGER1_RADEC",
    "Scene",
    "interstellar_scene",
    "perturb_bearings",
    "random_unit_vectors",
    "runway_beacons",
    "runway_lights",
    "runway_scene",
    "train_beacons",
    "train_scene",
]

AU_PER_PARSEC = 648000.0 / np.pi
"""Astronomical units in one parsec (IAU 2015: 1 pc = 648000/pi au), about 206264.8."""

VOYAGER1_RADEC = (np.deg2rad(15.0 * (17.0 + 13.0 / 60.0)), np.deg2rad(12.0 + 25.0 / 60.0))
"""Right ascension and declination (radians) of about where Voyager 1 is heading, 17h13m +12d25m."""

_UP = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True, eq=False)
class Scene:
    """One simulated observation of a catalog from a point on a known line.

    Attributes
    ----------
    name : str
        ``"train"``, ``"runway"`` or ``"interstellar"``.
    line : Line
        The observer's line of motion, world frame.
    catalog : numpy.ndarray, shape (N, 3)
        Catalog points, world frame, in ``unit``.
    labels : tuple of str, length N
        A name for each catalog point (``"pole 3, beacon 2"``, ``"HIP 71683"``).
    kinds : tuple of str, length N
        What each catalog point is (``"beacon"``, ``"edge light"``, ``"star"``).
    position : float
        True position :math:`s` of the observer along the line, in ``unit``.
    bearings : numpy.ndarray, shape (M, 3)
        Measured unit bearings, world frame, in random order; the first
        detections are not necessarily the real ones.
    truth : numpy.ndarray of int, shape (M,)
        Catalog row of each bearing, or -1 for a spurious detection.
    sigma : float
        Bearing noise, radians per tangent-plane axis.
    unit : str
        Length unit of ``catalog`` and ``position``: ``"m"`` or ``"pc"``.
    """

    name: str
    line: Line
    catalog: np.ndarray
    labels: tuple
    kinds: tuple
    position: float
    bearings: np.ndarray
    truth: np.ndarray
    sigma: float
    unit: str

    @property
    def observer(self) -> np.ndarray:
        """True observer position, world frame, shape (3,)."""
        return self.line.point_at(self.position)

    @property
    def spurious(self) -> np.ndarray:
        """Mask of the spurious detections, shape (M,)."""
        return self.truth < 0

    @property
    def n_spurious(self) -> int:
        """Number of spurious detections."""
        return int(self.spurious.sum())

    def invariants(self) -> np.ndarray:
        """Clocking angles of the catalog points about the line (Eq. 24), radians, shape (N,)."""
        return catalog2invariant(self.catalog, self.line)


def random_unit_vectors(n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` directions uniform on the sphere, shape (n, 3).

    Examples
    --------
    >>> u = random_unit_vectors(4, np.random.default_rng(0))
    >>> u.shape, bool(np.allclose(np.linalg.norm(u, axis=1), 1.0))
    ((4, 3), True)
    """
    n = as_integer(n, "n", minimum=0)
    v = as_generator(rng).standard_normal((n, 3))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _unit_vectors_in_cone(n: int, axis: np.ndarray, half_angle: float, rng) -> np.ndarray:
    """``n`` directions uniform over the cap of ``half_angle`` radians about the unit ``axis``."""
    cos_t = 1.0 - rng.uniform(0.0, 1.0, n) * (1.0 - np.cos(half_angle))
    sin_t = np.sqrt(np.maximum(0.0, 1.0 - cos_t * cos_t))
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    e1, e2 = orthonormal_basis(axis)
    return (
        cos_t[:, None] * axis
        + (sin_t * np.cos(phi))[:, None] * e1
        + (sin_t * np.sin(phi))[:, None] * e2
    )


def perturb_bearings(bearings, sigma, rng: np.random.Generator) -> np.ndarray:
    r"""Unit bearings moved by isotropic angular noise of ``sigma`` radians per tangent axis.

    With :math:`t_1, t_2` an orthonormal basis of the tangent plane at the unit
    bearing :math:`u` and :math:`w = a t_1 + b t_2`, :math:`a, b \sim N(0, \sigma^2)`,
    the measured bearing is the exponential map

    .. math:: \ell = \cos\lVert w\rVert\, u + \sin\lVert w\rVert\, \frac{w}{\lVert w\rVert},

    i.e. :math:`u` rotated by the angle :math:`\lVert w \rVert` towards :math:`w`.

    Parameters
    ----------
    bearings : array_like, shape (..., 3)
        True directions, any non-zero length.
    sigma : float or array_like, broadcastable to shape (...)
        Noise, radians, non-negative.
    rng : numpy.random.Generator or numpy.random.RandomState

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Unit bearings.

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> ell = perturb_bearings(np.tile([0.0, 0.0, 1.0], (20000, 1)), 1e-3, rng)
    >>> err = np.arccos(np.clip(ell[:, 2], -1, 1))  # Rayleigh, r.m.s. sqrt(2) sigma
    >>> bool(abs(np.sqrt(np.mean(err**2)) / 1e-3 - np.sqrt(2)) < 0.03)
    True
    """
    u = as_vectors(bearings, "bearings")
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    s = as_weights(sigma, "sigma", u.shape[:-1])
    rng = as_generator(rng)
    t1, t2 = orthonormal_basis(u)
    a = rng.standard_normal(u.shape[:-1]) * s
    b = rng.standard_normal(u.shape[:-1]) * s
    w = a[..., None] * t1 + b[..., None] * t2
    angle = np.hypot(a, b)
    with np.errstate(invalid="ignore", divide="ignore"):
        towards = np.where(angle[..., None] > 0, w / angle[..., None], 0.0)
    out = np.cos(angle)[..., None] * u + np.sin(angle)[..., None] * towards
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def _simulate(
    name, line, catalog, labels, kinds, position, visible, sigma, spurious, rng, unit
) -> Scene:
    """Bearings to the ``visible`` catalog rows from ``position``, noisy, plus ``spurious``."""
    rows = np.flatnonzero(visible)
    true = catalog[rows] - line.point_at(position)
    measured = perturb_bearings(true, sigma, rng) if rows.size else np.zeros((0, 3))
    bearings = np.concatenate([measured, np.asarray(spurious, dtype=np.float64).reshape(-1, 3)])
    truth = np.concatenate([rows, np.full(len(bearings) - rows.size, -1)]).astype(np.intp)
    order = rng.permutation(len(bearings))
    b, t = bearings[order], truth[order]
    for a in (catalog, b, t):
        a.flags.writeable = False
    return Scene(
        name, line, catalog, tuple(labels), tuple(kinds), float(position), b, t, float(sigma), unit
    )


def _stride_permutation(n: int) -> np.ndarray:
    """A fixed permutation of ``range(n)`` that spreads neighbours apart (golden-ratio stride)."""
    if n <= 2:
        return np.arange(n)
    stride = max(1, round(n * 0.6180339887))
    while np.gcd(stride, n) != 1:
        stride += 1
    return (np.arange(n) * stride) % n


def _track_frame(heading: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors along a level track of ``heading`` (radians from east) and to its left."""
    along = np.array([np.cos(heading), np.sin(heading), 0.0])
    left = np.cross(_UP, along)
    return along, left


# --------------------------------------------------------------------------- train


def train_beacons(
    *,
    n_poles: int = 20,
    pole_spacing: float = 40.0,
    beacons_per_pole: int = 2,
    camera_height: float = 3.0,
    heading: float = 0.35,
    pole_offsets: tuple[float, float] = (4.0, 4.5),
    heights: tuple[float, float] = (0.8, 12.0),
    first_pole: float = 40.0,
) -> tuple[Line, np.ndarray, tuple[str, ...]]:
    r"""The train's line and a catalog of beacons on poles, no two sharing a clocking angle.

    The camera rides ``camera_height`` metres above a straight level track of
    the given heading, so the line of motion is
    :math:`r(s) = [0, 0, h_c]^T + s\,[\cos\psi, \sin\psi, 0]^T`.  Poles stand
    every ``pole_spacing`` metres, alternately left and right of the track at
    the lateral ``pole_offsets``.  Seen along the track, a beacon at lateral
    offset :math:`d` and height :math:`h` is at elevation
    :math:`\phi = \operatorname{atan2}(h - h_c, d)`, which is its clocking angle
    up to a constant and a reflection (Eq. 24).  Heights are therefore chosen
    so that the elevations of all beacons on one side are evenly spaced over
    what the poles allow, :math:`[\operatorname{atan2}(h_{min} - h_c, d),
    \operatorname{atan2}(h_{max} - h_c, d)]`, and consecutive elevations go to
    far-apart poles: the design rule of Sec. VI.A that no two beacons may
    share a line-of-sight plane.

    Parameters
    ----------
    n_poles : int
        Number of poles, at least 2.
    pole_spacing : float
        Metres between consecutive poles along the track.
    beacons_per_pole : int
        Beacons on each pole, at least 1.
    camera_height : float
        Height of the camera above the rails, metres.
    heading : float
        Direction of the track, radians counterclockwise from east.
    pole_offsets : (float, float)
        Lateral distances of the left and the right poles from the track, metres.
    heights : (float, float)
        Lowest and highest beacon height above the rails, metres.
    first_pole : float
        Position of the first pole along the track, metres.

    Returns
    -------
    line : Line
    catalog : numpy.ndarray, shape (n_poles * beacons_per_pole, 3)
        Beacon positions, world frame, metres.
    labels : tuple of str
        ``"pole P beacon B"`` (1-based).

    Examples
    --------
    >>> line, cat, labels = train_beacons(n_poles=4, beacons_per_pole=2)
    >>> cat.shape, labels[0]
    ((8, 3), 'pole 1 beacon 1')
    >>> from viewinv.numeric import catalog2invariant
    >>> th = np.sort(catalog2invariant(cat, line))
    >>> bool(np.diff(th).min() > 0.1)  # all clocking angles well apart
    True
    """
    n_poles = as_integer(n_poles, "n_poles", minimum=2)
    bpp = as_integer(beacons_per_pole, "beacons_per_pole", minimum=1)
    spacing = as_real(pole_spacing, "pole_spacing", positive=True)
    hc = as_real(camera_height, "camera_height", positive=True)
    h_lo, h_hi = as_interval(heights, "heights", low="low", high="high")
    first_pole = as_real(first_pole, "first_pole")
    offsets = as_pair(pole_offsets, "pole_offsets", positive=True)
    along, left = _track_frame(as_real(heading, "heading"))
    line = Line(origin=(0.0, 0.0, hc), direction=along)
    poles_on = [np.arange(side, n_poles, 2) for side in (0, 1)]  # left: even poles
    points = np.zeros((n_poles * bpp, 3))
    labels = [""] * (n_poles * bpp)
    for side, poles in enumerate(poles_on):
        d = offsets[side]
        lo, hi = np.arctan2(h_lo - hc, d), np.arctan2(h_hi - hc, d)
        n_side = poles.size * bpp
        elevation = lo + (np.arange(n_side) + 0.5) * (hi - lo) / n_side
        elevation = elevation[_stride_permutation(n_side)]
        for q, pole in enumerate(poles):
            s_pole = first_pole + pole * spacing
            for b in range(bpp):
                phi = elevation[q * bpp + b]
                height = hc + d * np.tan(phi)
                lateral = d if side == 0 else -d
                row = pole * bpp + b
                points[row] = line.point_at(s_pole) + lateral * left + (height - hc) * _UP
                labels[row] = f"pole {pole + 1} beacon {b + 1}"
    points.flags.writeable = False
    return line, points, tuple(labels)


def train_scene(
    *,
    n_poles: int = 20,
    pole_spacing: float = 40.0,
    beacons_per_pole: int = 2,
    camera_height: float = 3.0,
    heading: float = 0.35,
    sigma: float = 2e-4,
    view: tuple[float, float] = (10.0, 200.0),
    n_spurious: int = 2,
    position: float | None = None,
    seed: int | None = 0,
) -> Scene:
    """A train on a straight track looking ahead at beacons on poles (Sec. VI.A, Fig. 4).

    The catalog is :func:`train_beacons`; the camera sees the beacons between
    ``view[0]`` and ``view[1]`` metres ahead along the track, with bearing
    noise ``sigma``, and ``n_spurious`` false detections inside its 30-degree
    half-angle field of view around the direction of travel.

    Parameters
    ----------
    n_poles, pole_spacing, beacons_per_pole, camera_height, heading
        As for :func:`train_beacons`.
    sigma : float
        Bearing noise, radians per axis (2e-4 is about half a pixel of a
        1920-pixel camera with a 50-degree field of view).
    view : (float, float)
        Nearest and farthest visible beacon, metres ahead along the track.
    n_spurious : int
        Spurious detections.
    position : float, optional
        True position along the track, metres; default uniform between the
        first pole and ``view[1]`` before the last one.
    seed : int, numpy.random.Generator, SeedSequence, BitGenerator or None
        Seed of the position, the noise and the spurious detections.

    Returns
    -------
    Scene

    Examples
    --------
    >>> sc = train_scene(position=300.0, seed=1)
    >>> sc.position, sc.n_spurious, bool((sc.truth >= 0).sum() >= 4)
    (300.0, 2, True)
    """
    rng = np.random.default_rng(as_seed(seed))
    near, far = as_interval(view, "view")
    sigma = as_real(sigma, "sigma", positive=True)
    n_spurious = as_integer(n_spurious, "n_spurious", minimum=0)
    first = 40.0
    line, catalog, labels = train_beacons(
        n_poles=n_poles,
        pole_spacing=pole_spacing,
        beacons_per_pole=beacons_per_pole,
        camera_height=camera_height,
        heading=heading,
        first_pole=first,
    )
    last = first + (n_poles - 1) * pole_spacing
    if position is None:
        position = rng.uniform(first, max(first, last - far))
    s = as_real(position, "position")
    ahead = line.position_of(catalog) - s
    visible = (ahead >= near) & (ahead <= far)
    spurious = _unit_vectors_in_cone(n_spurious, line.direction, np.deg2rad(30.0), rng)
    kinds = ("beacon",) * len(catalog)
    return _simulate("train", line, catalog, labels, kinds, s, visible, sigma, spurious, rng, "m")


# --------------------------------------------------------------------------- runway


def runway_lights(
    *,
    length: float = 3000.0,
    width: float = 45.0,
    spacing: float = 60.0,
    light_height: float = 0.3,
) -> tuple[np.ndarray, tuple[str, ...]]:
    r"""Runway edge lights: two rows along the edges of a runway on the x axis (east).

    The runway runs from :math:`x = 0` to ``length`` with its centreline on the
    x axis; the lights stand ``light_height`` metres high every ``spacing``
    metres at :math:`y = \pm` ``width``/2.  Every light of one row lies on one
    line parallel to the centreline, so with the line of motion it spans one
    plane: all lights of a row share one clocking angle (Eq. 24).

    Returns
    -------
    catalog : numpy.ndarray, shape (2 * n, 3)
        Light positions, world frame, metres (left row first).
    labels : tuple of str
        ``"left edge light 7"``.

    Examples
    --------
    >>> cat, labels = runway_lights(length=120.0, spacing=60.0)
    >>> cat.shape, labels[-1]
    ((6, 3), 'right edge light 3')
    """
    length = as_real(length, "length", positive=True)
    width = as_real(width, "width", positive=True)
    spacing = as_real(spacing, "spacing", positive=True)
    light_height = as_real(light_height, "light_height")
    x = np.arange(0.0, length + 0.5 * spacing, spacing)
    rows, labels = [], []
    for side, y in (("left", 0.5 * width), ("right", -0.5 * width)):
        rows.append(np.stack([x, np.full_like(x, y), np.full_like(x, light_height)], axis=-1))
        labels += [f"{side} edge light {i + 1}" for i in range(x.size)]
    return np.concatenate(rows), tuple(labels)


def runway_beacons(
    *,
    n_beacons: int = 8,
    length: float = 3000.0,
    camera_height: float = 4.0,
    elevations: tuple[float, float] = (np.deg2rad(-1.0), np.deg2rad(16.0)),
    lateral: tuple[float, float] = (150.0, 40.0),
) -> tuple[np.ndarray, tuple[str, ...]]:
    r"""Beacons off the planes of the edge lights, each with its own clocking angle.

    Beacon ``j`` stands left of the runway for even ``j`` and right for odd
    ``j``.  On each side the beacons' elevations above the camera, seen along
    the runway, are evenly spaced over ``elevations`` (the right side offset
    by half a step), the low ones farther out (``lateral`` from far to near),
    and the height follows as :math:`h = h_c + d \tan\phi`: masts of a few
    metres to about 17 m at 40-150 m from the centreline.  Along the runway
    they are spread from 250 m to 250 m past its end, in a scrambled order.

    Returns
    -------
    catalog : numpy.ndarray, shape (n_beacons, 3)
        Beacon positions, world frame, metres.
    labels : tuple of str
        ``"beacon 3"`` (1-based).

    Examples
    --------
    >>> cat, labels = runway_beacons(n_beacons=4)
    >>> cat.shape, bool((cat[:, 2] > 0).all())
    ((4, 3), True)
    """
    n = as_integer(n_beacons, "n_beacons", minimum=0)
    length = as_real(length, "length", positive=True)
    hc = as_real(camera_height, "camera_height", positive=True)
    lo, hi = as_pair(elevations, "elevations")
    if not -np.pi / 2 < lo < hi < np.pi / 2:
        raise ViewinvError(
            f"elevations must be (low, high) with -pi/2 < low < high < pi/2, got {(lo, hi)!r}"
        )
    lateral = as_pair(lateral, "lateral", positive=True)
    if n == 0:
        return np.zeros((0, 3)), ()
    points = np.zeros((n, 3))
    x_at = np.linspace(250.0, length + 250.0, n)[_stride_permutation(n)]
    for side in (0, 1):
        idx = np.arange(side, n, 2)
        m = idx.size
        if m == 0:
            continue
        shift = 0.5 if side == 0 else 1.0
        step = (hi - lo) / (m + 0.5)
        phi = lo + (np.arange(m) + shift) * step
        d = np.linspace(lateral[0], lateral[1], m) if m > 1 else np.array([lateral[0]])
        y = d if side == 0 else -d
        points[idx] = np.stack([x_at[idx], y, hc + d * np.tan(phi)], axis=-1)
    return points, tuple(f"beacon {j + 1}" for j in range(n))


def runway_scene(
    *,
    length: float = 3000.0,
    width: float = 45.0,
    light_spacing: float = 60.0,
    camera_height: float = 4.0,
    n_beacons: int = 8,
    sigma: float = 3e-4,
    view: tuple[float, float] = (30.0, 1500.0),
    n_spurious: int = 2,
    position: float | None = None,
    seed: int | None = 0,
) -> Scene:
    """An aircraft rolling along a runway's centreline (Sec. VI.B, Fig. 5).

    The catalog is the edge lights (:func:`runway_lights`) followed by the
    off-plane beacons (:func:`runway_beacons`); the camera,
    ``camera_height`` metres above the centreline, sees everything between
    ``view[0]`` and ``view[1]`` metres ahead.  The line of motion is
    :math:`r(s) = [s, 0, h_c]^T`.

    Parameters
    ----------
    length, width, light_spacing
        Runway length and width, and edge-light spacing, metres.
    camera_height : float
        Camera height above the runway, metres.
    n_beacons : int
        Off-plane beacons (0 for edge lights only).
    sigma : float
        Bearing noise, radians per axis.
    view : (float, float)
        Nearest and farthest visible object, metres ahead.
    n_spurious : int
        Spurious detections in the 30-degree half-angle field of view.
    position : float, optional
        True position along the runway, metres; default uniform over the
        first ``length - 1000`` metres.
    seed : int, numpy.random.Generator, SeedSequence, BitGenerator or None
        Seed of the position, the noise and the spurious detections.

    Returns
    -------
    Scene
        ``kinds`` tells edge lights from beacons.

    Examples
    --------
    >>> sc = runway_scene(position=500.0, seed=2)
    >>> sorted(set(sc.kinds)), sc.n_spurious
    (['beacon', 'edge light'], 2)
    """
    rng = np.random.default_rng(as_seed(seed))
    near, far = as_interval(view, "view")
    sigma = as_real(sigma, "sigma", positive=True)
    n_spurious = as_integer(n_spurious, "n_spurious", minimum=0)
    hc = as_real(camera_height, "camera_height", positive=True)
    lights, light_labels = runway_lights(length=length, width=width, spacing=light_spacing)
    beacons, beacon_labels = runway_beacons(n_beacons=n_beacons, length=length, camera_height=hc)
    catalog = np.concatenate([lights, beacons])
    labels = light_labels + beacon_labels
    kinds = ("edge light",) * len(lights) + ("beacon",) * len(beacons)
    line = Line(origin=(0.0, 0.0, hc), direction=(1.0, 0.0, 0.0))
    if position is None:
        position = rng.uniform(0.0, max(0.0, length - 1000.0))
    s = as_real(position, "position")
    ahead = catalog[:, 0] - s
    visible = (ahead >= near) & (ahead <= far)
    spurious = _unit_vectors_in_cone(n_spurious, line.direction, np.deg2rad(30.0), rng)
    return _simulate("runway", line, catalog, labels, kinds, s, visible, sigma, spurious, rng, "m")


# --------------------------------------------------------------------------- interstellar


def interstellar_scene(
    stars: StarCatalog,
    *,
    direction=VOYAGER1_RADEC,
    distance_au: float = 1000.0,
    sigma: float = np.deg2rad(1.0 / 3600.0),
    sensor_magnitude: float | None = None,
    n_spurious: int = 2,
    seed: int | None = 0,
) -> Scene:
    """A probe on a straight line out of the solar system, seeing real stars (Sec. VI.C, Fig. 6).

    The line starts at the solar-system barycentre and points to ``direction``;
    the probe is ``distance_au`` astronomical units along it.  Its star camera
    sees every catalog star of magnitude at most ``sensor_magnitude`` (all of
    them by default) in any direction, with bearing noise ``sigma``, and
    ``n_spurious`` detections in random directions.  Catalog positions are
    taken as exact: the simulation is of the measurement, not of the
    catalogue's parallax errors (which, at 1000 au, are far larger than the
    probe's displacement for all but the nearest stars).

    Parameters
    ----------
    stars : StarCatalog
        Catalog stars (:func:`viewinv.applications.hipparcos.load_star_catalog`), parsecs.
    direction : (float, float) or array_like, shape (3,)
        Right ascension and declination of the trajectory (radians), or an
        ICRS direction vector; default :data:`VOYAGER1_RADEC`.
    distance_au : float
        Distance travelled from the barycentre, au.
    sigma : float
        Bearing noise, radians per axis (default one arcsecond).
    sensor_magnitude : float, optional
        Faintest star the camera detects.
    n_spurious : int
        Spurious detections.
    seed : int, numpy.random.Generator, SeedSequence, BitGenerator or None
        Seed of the noise and the spurious detections.

    Returns
    -------
    Scene
        In parsecs; ``position`` is ``distance_au`` / :data:`AU_PER_PARSEC`.
    """
    if not isinstance(stars, StarCatalog):
        raise ViewinvError(f"stars must be a StarCatalog, got {type(stars).__name__}")
    if len(stars) == 0:
        raise ViewinvError("stars must hold at least one star, got an empty catalog")
    rng = np.random.default_rng(as_seed(seed))
    sigma = as_real(sigma, "sigma", positive=True)
    n_spurious = as_integer(n_spurious, "n_spurious", minimum=0)
    dist = as_real(distance_au, "distance_au", non_negative=True)
    d = coerce_real(direction, "direction")
    if d.shape == (2,):
        d = radec2unit(d[0], d[1])
    line = Line(origin=(0.0, 0.0, 0.0), direction=d)
    visible = np.ones(len(stars), bool)
    if sensor_magnitude is not None:
        visible = stars.magnitude <= as_real(sensor_magnitude, "sensor_magnitude")
    labels = tuple(f"HIP {h}" for h in stars.hip.tolist())
    kinds = ("star",) * len(stars)
    spurious = random_unit_vectors(n_spurious, rng)
    return _simulate(
        "interstellar",
        line,
        np.array(stars.positions),
        labels,
        kinds,
        dist / AU_PER_PARSEC,
        visible,
        sigma,
        spurious,
        rng,
        "pc",
    )
