"""Atomic file writes: a temporary file in the same folder, then a rename.

Either the whole file appears or nothing does; a failed write leaves an
existing file at that path untouched.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from creator_nb.errors import ExportError

__all__ = ["write_atomic"]


def write_atomic(path, data, error=ExportError):
    """Write ``data`` (bytes or str) to ``path`` atomically.

    Parameters
    ----------
    path : str or os.PathLike
    data : bytes or str
        A str is written as UTF-8.
    error : type
        The :class:`~creator_nb.errors.CreatorError` subclass raised on failure.

    Returns
    -------
    pathlib.Path
    """
    path = Path(path)
    if isinstance(data, str):
        data = data.encode("utf-8")
    if path.is_dir():
        raise error(f"{path} is a folder, not a file name.", "Give a file name such as 'model.glb'.")
    blocker = next((p for p in path.parents if p.exists() and not p.is_dir()), None)
    if blocker is not None:
        raise error(f"Cannot write {path}: {blocker} is a file, not a folder.",
                    "Choose a folder that exists, or another name for the new folder.")
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=path.suffix)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise error(f"could not write {path}: {exc.strerror or exc}.",
                    "Check that the folder exists and that you may write there.") from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
    return path
