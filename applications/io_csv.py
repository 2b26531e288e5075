"""Read the CSV files of ``viewinv locate``: the file edge of identification.

Two formats, each with a header line naming its columns, found by name in
any order (case and spaces around fields ignored, other columns such as a
magnitude ignored, a UTF-8 byte-order mark allowed, blank lines skipped):

* a catalog, ``id,x,y,z``: a non-empty unique identifier and a world-frame
  point (any length unit) per row;
* observations, ``bx,by,bz``: a world-frame bearing from the observer
  towards a detection per row, any positive scale; or ``u,v``, pixel
  coordinates of the detection (:func:`read_frames_csv` with ``pixels``);
  with an optional ``frame`` column, an integer grouping the rows into
  frames in ascending order (a sequence of frames in one file).

Every problem raises :class:`~viewinv.errors.InputFileError` naming the file
and the line: ``"obs.csv:4: field by is not a number: 'abc'"``.  The
numeric work happens elsewhere (:mod:`viewinv.numeric.identify`).
"""

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from viewinv.errors import InputFileError

from ._files import unreadable

__all__ = [
    "CATALOG_HEADER",
    "FRAME_COLUMN",
    "OBSERVATIONS_HEADER",
    "PIXELS_HEADER",
    "CatalogTable",
    "FrameTable",
    "read_catalog_csv",
    "read_frames_csv",
    "read_observations_csv",
]

CATALOG_HEADER = ("id", "x", "y", "z")
"""Columns a catalog CSV file must have (any order, others ignored)."""

OBSERVATIONS_HEADER = ("bx", "by", "bz")
"""Columns an observations CSV file must have (any order, others ignored)."""

PIXELS_HEADER = ("u", "v")
"""Columns an observations CSV file of pixel coordinates must have (any order, others ignored)."""

FRAME_COLUMN = "frame"
"""Optional column of an observations CSV file: the frame each row belongs to, ascending."""


@dataclass(frozen=True, eq=False)
class CatalogTable:
    """A catalog as read from CSV.

    Attributes
    ----------
    ids : tuple of str, length N
        Identifiers, as written in the file.
    points : numpy.ndarray, shape (N, 3)
        World-frame points (read-only).
    lines : tuple of int, length N
        Line of the file each row was read from (1 is the header).
    """

    ids: tuple
    points: np.ndarray
    lines: tuple = ()


def read_catalog_csv(path) -> CatalogTable:
    """Read a catalog CSV file (columns ``id``, ``x``, ``y``, ``z`` in any order, others ignored).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    CatalogTable

    Raises
    ------
    viewinv.errors.InputFileError
        Missing or unreadable file, a header missing a column or naming one
        twice, a row with the wrong number of fields, an empty or repeated id,
        a coordinate that is not a finite number, no rows.
    """
    path = Path(path)
    ids: list[str] = []
    first_line: dict[str, int] = {}
    rows = []
    lines = []
    for line, fields in _rows(path, CATALOG_HEADER, "catalog"):
        ident = fields[0]
        if not ident:
            raise InputFileError(f"{path}:{line}: field id is empty")
        if ident in first_line:
            raise InputFileError(
                f"{path}:{line}: id {ident!r} repeats the id of line {first_line[ident]}"
            )
        first_line[ident] = line
        ids.append(ident)
        lines.append(line)
        rows.append(_numbers(path, line, CATALOG_HEADER[1:], fields[1:]))
    points = np.array(rows, dtype=np.float64).reshape(-1, 3)
    points.flags.writeable = False
    return CatalogTable(tuple(ids), points, tuple(lines))


def read_observations_csv(path) -> np.ndarray:
    """Read an observations CSV file (columns ``bx``, ``by``, ``bz`` in any order, others ignored).

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    numpy.ndarray, shape (M, 3)
        World-frame bearings, as written (not normalised; read-only).

    Raises
    ------
    viewinv.errors.InputFileError
        Missing or unreadable file, a header missing a column or naming one
        twice, a row with the wrong number of fields, a component that is not
        a finite number, an all-zero bearing, no rows.
    """
    path = Path(path)
    rows = []
    for line, fields in _rows(path, OBSERVATIONS_HEADER, "observations"):
        b = _numbers(path, line, OBSERVATIONS_HEADER, fields)
        if not any(b):
            raise InputFileError(f"{path}:{line}: bearing must be non-zero, got {','.join(fields)}")
        rows.append(b)
    bearings = np.array(rows, dtype=np.float64).reshape(-1, 3)
    bearings.flags.writeable = False
    return bearings


@dataclass(frozen=True, eq=False)
class FrameTable:
    """Observations as read from CSV, in frames.

    Attributes
    ----------
    values : numpy.ndarray, shape (M, 3) or (M, 2)
        World-frame bearings (``bx,by,bz``) or pixel coordinates (``u,v``), read-only.
    frames : tuple of int, length F
        The frame numbers, ascending (``(0,)`` for a file without a frame column).
    starts : tuple of int, length F + 1
        Row ``starts[f]`` to ``starts[f + 1]`` of ``values`` belong to frame ``frames[f]``.
    lines : tuple of int, length M
        Line of the file each row was read from (1 is the header).
    has_frames : bool
        Whether the file has a frame column.
    """

    values: np.ndarray
    frames: tuple
    starts: tuple
    lines: tuple
    has_frames: bool

    def frame(self, f: int) -> np.ndarray:
        """The rows of the ``f``-th frame (0-based, in file order)."""
        return self.values[self.starts[f] : self.starts[f + 1]]


def read_frames_csv(path, *, pixels: bool = False) -> FrameTable:
    """Read observations, bearings or pixels, with an optional ``frame`` column.

    Parameters
    ----------
    path : str or os.PathLike
    pixels : bool
        Columns ``u,v`` (pixels) instead of ``bx,by,bz`` (bearings).

    Returns
    -------
    FrameTable

    Raises
    ------
    viewinv.errors.InputFileError
        As :func:`read_observations_csv`; and a frame that is not an integer
        or smaller than the frame of the row before it (frames must come in
        ascending order, each frame's rows together).
    """
    path = Path(path)
    header = PIXELS_HEADER if pixels else OBSERVATIONS_HEADER
    values, frames, lines, has_frames = [], [], [], None
    for line, fields, frame in _rows(path, header, "observations", optional=FRAME_COLUMN):
        has_frames = frame is not None
        v = _numbers(path, line, header, fields)
        if not pixels and not any(v):
            raise InputFileError(f"{path}:{line}: bearing must be non-zero, got {','.join(fields)}")
        if has_frames:
            number = _frame_number(path, line, frame)
            if frames and number < frames[-1]:
                raise InputFileError(
                    f"{path}:{line}: frame {number} after frame {frames[-1]}: the rows must come "
                    "in ascending order of frame, each frame's rows together"
                )
            frames.append(number)
        values.append(v)
        lines.append(line)
    table = np.array(values, dtype=np.float64).reshape(-1, len(header))
    table.flags.writeable = False
    numbers = np.asarray(frames if has_frames else [0] * len(values))
    starts = np.r_[np.flatnonzero(np.r_[True, numbers[1:] != numbers[:-1]]), numbers.size]
    return FrameTable(
        table,
        tuple(int(numbers[s]) for s in starts[:-1]),
        tuple(int(s) for s in starts),
        tuple(lines),
        bool(has_frames),
    )


def _frame_number(path: Path, line: int, text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise InputFileError(f"{path}:{line}: field frame is not an integer: {text!r}") from None


def _rows(path: Path, header: tuple[str, ...], what: str, optional: str | None = None):
    """``(line number, fields of the columns in header)`` of each data row, after the header.

    With ``optional``, a column name that may be present: each row is then
    ``(line, fields, value of that column or None)``.
    """
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{path}: not UTF-8 text: {exc.reason}") from None
    except OSError as exc:
        raise unreadable(path, exc, f"the {what} CSV") from None
    expected = ",".join(header)
    reader = csv.reader(text.splitlines())
    columns = None
    count = 0
    try:
        for fields in reader:
            fields = [f.strip() for f in fields]
            if not any(fields):
                continue
            line = reader.line_num
            if columns is None:
                columns, names = _columns(path, line, fields, header), ",".join(fields)
                lowered = [f.lower() for f in fields]
                extra = lowered.index(optional) if optional in lowered else None
                if optional is not None and lowered.count(optional) > 1:
                    raise InputFileError(
                        f"{path}:{line}: column {optional} appears {lowered.count(optional)} times"
                    )
                continue
            if len(fields) != names.count(",") + 1:
                raise InputFileError(
                    f"{path}:{line}: expected {names.count(',') + 1} fields ({names}), "
                    f"got {len(fields)}"
                )
            count += 1
            chosen = [fields[k] for k in columns]
            if optional is None:
                yield line, chosen
            else:
                yield line, chosen, None if extra is None else fields[extra]
    except csv.Error as exc:
        raise InputFileError(f"{path}:{reader.line_num}: malformed CSV: {exc}") from None
    if columns is None:
        raise InputFileError(f"{path}: the file is empty, expected the header {expected}")
    if not count:
        raise InputFileError(f"{path}: no {what} rows after the header {names}")


def _columns(path: Path, line: int, fields: list[str], header: tuple[str, ...]) -> list[int]:
    """Position of each ``header`` column among the header ``fields`` (by name, any case)."""
    names = [f.lower() for f in fields]
    positions = []
    for name in header:
        found = [k for k, n in enumerate(names) if n == name]
        if not found:
            raise InputFileError(
                f"{path}:{line}: missing column {name} (the header must name "
                f"{', '.join(header)} in any order; got {','.join(fields)!r})"
            )
        if len(found) > 1:
            raise InputFileError(f"{path}:{line}: column {name} appears {len(found)} times")
        positions.append(found[0])
    return positions


def _numbers(path: Path, line: int, names: tuple[str, ...], fields: list[str]) -> list[float]:
    out = []
    for name, text in zip(names, fields, strict=True):
        try:
            value = float(text)
        except ValueError:
            raise InputFileError(f"{path}:{line}: field {name} is not a number: {text!r}") from None
        if not math.isfinite(value):
            raise InputFileError(f"{path}:{line}: field {name} must be finite, got {text!r}")
        out.append(value)
    return out
