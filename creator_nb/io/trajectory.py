"""Motion-path trajectories as CSV: one ``t, x, y, z`` row per sample.

A header row (any non-numeric first row, e.g. ``t,x,y,z``) is skipped; commas,
semicolons, tabs or spaces separate the values. Times are seconds and must
increase; positions are world units (y up). Bad rows raise
:class:`~creator_nb.errors.MotionFileError` naming the line.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from creator_nb.errors import MotionFileError
from creator_nb.io.atomic import write_atomic

__all__ = ["read_trajectory_csv", "write_trajectory_csv"]

_SPLIT = re.compile(r"[,;\t ]+")


def read_trajectory_csv(path, *, name=None):
    """Read a ``t, x, y, z`` trajectory.

    Parameters
    ----------
    path : path, or bytes / str of the file's content (an upload)
    name : str, optional
        The file's name in messages (default the path's).

    Returns
    -------
    times : (k,) float64
    P : (k, 3) float64
    """
    if isinstance(path, (bytes, bytearray, memoryview)):
        try:
            text = bytes(path).decode("utf-8-sig")
        except UnicodeDecodeError:
            raise MotionFileError(f"{name or 'The path file'} is not a text file of t, x, y, z rows.",
                                  "Save the trajectory as CSV text.") from None
        lines = text.splitlines()
        path = Path(name or "path.csv")
    else:
        path = Path(path)
        try:
            lines = path.read_text(encoding="utf-8-sig").splitlines()
        except OSError as exc:
            raise MotionFileError(f"cannot read {path}: {exc.strerror or exc}.", "Check the file name.") from None
        except UnicodeDecodeError:
            raise MotionFileError(f"{path.name} is not a text file of t, x, y, z rows.",
                                  "Save the trajectory as CSV text.") from None
    if name:
        path = Path(name)
    rows = []
    for no, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        parts = [p for p in _SPLIT.split(text) if p]
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            if not rows and no == next(i for i, l in enumerate(lines, 1) if l.strip()):
                continue                            # the header
            raise MotionFileError(f"{path.name}, line {no}: {text[:40]!r} is not four numbers t, x, y, z.",
                                  "Each row holds a time in seconds and a position x, y, z.") from None
        if len(vals) != 4:
            raise MotionFileError(f"{path.name}, line {no}: {len(vals)} values; expected t, x, y, z.")
        if not np.all(np.isfinite(vals)):
            raise MotionFileError(f"{path.name}, line {no}: a value is not a finite number.")
        if rows and vals[0] <= rows[-1][1][0]:
            raise MotionFileError(f"{path.name}, line {no}: time {vals[0]:g} does not come after "
                                  f"{rows[-1][1][0]:g}.", "Sort the rows by time.")
        rows.append((no, vals))
    if len(rows) < 2:
        raise MotionFileError(f"{path.name} has {len(rows)} samples; a path needs at least two.")
    data = np.array([v for _, v in rows])
    return data[:, 0].copy(), data[:, 1:].copy()


def write_trajectory_csv(path, times, P):
    """Write ``t, x, y, z`` rows (with a header), atomically."""
    times = np.asarray(times, float).reshape(-1)
    P = np.asarray(P, float).reshape(-1, 3)
    if len(times) != len(P):
        raise MotionFileError(f"{len(times)} times but {len(P)} points.")
    text = "t,x,y,z\n" + "".join(f"{t:.6f},{x:.6f},{y:.6f},{z:.6f}\n" for t, (x, y, z) in zip(times, P))
    return write_atomic(path, text, MotionFileError)
