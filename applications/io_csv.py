"""Read the CSV files of ``viewinv locate``: the file edge of identification.

Two formats, each with a header line naming its columns, found by name in
any order (case and spaces around fields ignored, other columns such as a
magnitude ignored, a UTF-8 byte-order mark allowed, blank lines skipped):

* a catalog, ``id,x,y,z``: a non-empty unique identifier and a world-frame
  point (any length unit) per row;
* observations, ``bx,by,bz``: a world-frame bearing from the observer
  towards a detection per row, any positive scale.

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
    "OBSERVATIONS_HEADER",
    "CatalogTable",
    "read_catalog_csv",
    "read_observations_csv",
]

CATALOG_HEADER = ("id", "x", "y", "z")
"""Columns a catalog CSV file must have (any order, others ignored)."""

OBSERVATIONS_HEADER = ("bx", "by", "bz")
"""Columns an observations CSV file must have (any order, others ignored)."""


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


def _rows(path: Path, header: tuple[str, ...], what: str):
    """``(line number, fields of the columns in header)`` of each data row, after the header."""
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
                continue
            if len(fields) != names.count(",") + 1:
                raise InputFileError(
                    f"{path}:{line}: expected {names.count(',') + 1} fields ({names}), "
                    f"got {len(fields)}"
                )
            count += 1
            yield line, [fields[k] for k in columns]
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
