"""The errors of the applications' file readers, worded once.

:mod:`viewinv.applications.io_csv` and :mod:`viewinv.applications.hipparcos`
both turn an :class:`OSError` into an :class:`~viewinv.errors.InputFileError`
that names the file and says which file was expected.
"""

from pathlib import Path

from viewinv.errors import InputFileError

__all__ = ["unreadable"]


def unreadable(path: Path, exc: OSError, what: str) -> InputFileError:
    """The error for ``path`` that could not be opened or read, ``what`` saying which file it is.

    Examples
    --------
    >>> print(unreadable(Path("obs.csv"), FileNotFoundError(2, "No such file"), "the observations CSV"))
    obs.csv: no such file (the observations CSV)
    >>> print(unreadable(Path("hip2.dat"), PermissionError(13, "Permission denied"), "hip2.dat"))
    hip2.dat: cannot read the file: Permission denied
    """
    if isinstance(exc, FileNotFoundError):
        return InputFileError(f"{path}: no such file ({what})")
    return InputFileError(f"{path}: cannot read the file: {exc.strerror or exc}")
