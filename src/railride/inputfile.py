"""The one check of a file railride reads: it exists, is regular, is small enough.

Profiles, rig records and element parameter files all go through
:func:`check_input_file` before they are opened, so a device (``/dev/zero``),
a pipe or a folder is refused before a byte is read.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from .errors import InputError

__all__ = ["check_input_file", "write_new_file", "cell_number"]


def cell_number(cell: str) -> float:
    """The number in a CSV cell, as ``float`` reads it but for underscores.

    Python's ``float`` takes "8_0" for 80 (its digit grouping); in a data
    file it is a typing slip, not a number.

    Raises
    ------
    ValueError
        For a cell that is not a number, as ``float`` does.
    """
    if "_" in cell:
        raise ValueError(f"{cell!r} holds an underscore")
    return float(cell)


def check_input_file(path, what: str, allowed: str, max_bytes: int) -> Path:
    """Check that an input file exists, is a regular file, is not too large.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    what : str
        What it holds, for messages ("profile", "rig record").
    allowed : str
        What is allowed instead, for messages ("a CSV file with columns ...").
    max_bytes : int
        Largest size read [bytes].

    Raises
    ------
    InputError
        Naming the file and what is wrong with it.
    """
    path = Path(path)
    try:
        info = path.stat()
    except FileNotFoundError:
        raise InputError(f"{path}: no such {what} file") from None
    except OSError as error:
        raise InputError(f"{path}: cannot read the {what}: {error.strerror}") \
            from None
    if not stat.S_ISREG(info.st_mode):
        raise InputError(f"{path}: not a regular file (a device, pipe or folder); "
                         f"allowed: {allowed}")
    if info.st_size > max_bytes:
        raise InputError(f"{path}: the {what} file is {info.st_size / 2**20:.0f} MiB;"
                         f" allowed: at most {max_bytes / 2**20:.0f} MiB")
    if not os.access(path, os.R_OK):
        raise InputError(f"{path}: cannot read the {what}: permission denied")
    return path


def write_new_file(path, text: str, what: str) -> Path:
    """Write a new text file whole, then link it into place.

    A reader never sees it half-written, and an existing file is never
    overwritten.

    Raises
    ------
    InputError
        If the file exists or cannot be written (naming ``what`` it is).
    """
    import tempfile

    path = Path(path)
    partial = None
    try:
        handle, partial = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.",
                                           suffix=".partial")
        with os.fdopen(handle, "w", encoding="utf-8") as out:
            out.write(text)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(partial, 0o666 & ~mask)
        os.link(partial, path)  # fails if the file exists: nothing overwritten
    except FileExistsError:
        raise InputError(f"{path}: exists already; allowed: a new file (nothing "
                         "is overwritten)") from None
    except OSError as error:
        raise InputError(f"{path}: cannot write the {what}: "
                         f"{error.strerror or error}") from None
    finally:
        if partial is not None:
            Path(partial).unlink(missing_ok=True)
    return path
