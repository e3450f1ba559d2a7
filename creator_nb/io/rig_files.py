"""Rig files: AnimatedDrawings ``char_cfg.yaml``, libigl TGF skeletons and DMAT matrices.

* ``char_cfg.yaml`` (Smith et al., "A method for animating children's
  drawings of the human figure", the AnimatedDrawings project): ``width``,
  ``height`` and ``skeleton``, a list of ``{name, parent, loc: [x, y]}`` in
  texture pixels (origin top-left, y down), the root's parent null. Nothing is
  assumed about the body plan (quadrupeds have a horizontal spine).
* TGF ("trivial graph format", as libigl writes skeletons): one line per
  joint ``index x y z ...`` (1-based, extra columns ignored), ``#``, one line
  per bone ``parent child [flags]`` (1-based), ``#``.
* DMAT (libigl's dense matrix): ``cols rows`` then the values column-major,
  in ASCII; or, binary, a ``0 0`` line, the ``cols rows`` line and
  little-endian float64 values.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from creator_nb.errors import RigError
from creator_nb.model.skeleton import Skeleton

__all__ = ["read_char_cfg", "read_tgf", "write_tgf", "read_dmat", "write_dmat"]


def _read_text(path, what):
    path = Path(path)
    try:
        return path.read_text()
    except OSError as exc:
        raise RigError(f"Cannot read the {what} {path.name}: {exc.strerror or exc}.",
                       "Check the file's path.") from None


def read_char_cfg(path):
    """Read an AnimatedDrawings ``char_cfg.yaml`` as a skeleton in texture pixels.

    Joints that sit exactly on their parent (AnimatedDrawings puts ``hip`` on
    ``root``) would make zero-length bones; they are merged into the parent
    and listed in ``extra["aliases"]``.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    skeleton : Skeleton
        ``J`` in pixels (x right, y down, z = 0), file order minus merged joints.
    extra : dict
        ``width``, ``height``, ``aliases`` (merged name -> kept name),
        ``names_in_file``, and ``texture`` / ``mask`` paths when those files
        sit beside it.
    """
    import yaml

    path = Path(path)
    text = _read_text(path, "character file")
    try:
        cfg = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise RigError(f"{path.name} is not valid YAML: {exc}.") from None
    if not isinstance(cfg, dict) or not isinstance(cfg.get("skeleton"), list) or not cfg["skeleton"]:
        raise RigError(f"{path.name} has no 'skeleton' list.",
                       "An AnimatedDrawings char_cfg.yaml lists joints as {name, parent, loc}.")
    names, parents, locs = [], [], []
    for i, j in enumerate(cfg["skeleton"]):
        if not isinstance(j, dict) or "name" not in j or "loc" not in j:
            raise RigError(f"Joint {i + 1} of {path.name} needs a name and a loc.")
        try:
            loc = np.asarray(j["loc"], dtype=float).ravel()
        except (TypeError, ValueError):
            loc = np.zeros(0)
        if loc.size != 2 or not np.isfinite(loc).all():
            raise RigError(f"Joint {j['name']!r} in {path.name} has loc {j['loc']!r}; expected [x, y].")
        names.append(str(j["name"]))
        parents.append(None if j.get("parent") is None else str(j["parent"]))
        locs.append(loc)
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise RigError(f"{path.name} names two joints {dup!r}.")
    for n, p in zip(names, parents):
        if p is not None and p not in names:
            raise RigError(f"Joint {n!r} in {path.name} has parent {p!r}, which is not a joint.")
    J = np.column_stack([np.asarray(locs), np.zeros(len(locs))])
    P = np.array([-1 if p is None else names.index(p) for p in parents], dtype=np.int64)
    # merge joints sitting on their parent
    aliases = {}
    keep = np.ones(len(names), bool)
    for c in range(len(names)):
        p = P[c]
        if p >= 0 and np.array_equal(J[c], J[p]):
            keep[c] = False
            P[P == c] = p
            target = p
            while not keep[target]:
                target = P[target]
            aliases[names[c]] = names[target]
    for a, t in list(aliases.items()):  # follow chains of merges
        while t in aliases:
            t = aliases[t]
        aliases[a] = t
    new_index = np.cumsum(keep) - 1
    Pk = np.where(P[keep] >= 0, new_index[np.maximum(P[keep], 0)], -1)
    skeleton = Skeleton(J[keep], Pk, names=[n for n, k in zip(names, keep) if k])
    extra = {"width": cfg.get("width"), "height": cfg.get("height"), "aliases": aliases,
             "names_in_file": names}
    for key in ("texture", "mask"):
        f = path.parent / f"{key}.png"
        if f.exists():
            extra[key] = f
    return skeleton, extra


def read_tgf(path, return_edges=False):
    """Read a libigl TGF skeleton.

    Parameters
    ----------
    path : str or Path
    return_edges : bool
        Also return the bone edges in file order (libigl orders weight
        columns by them).

    Returns
    -------
    skeleton : Skeleton
    BE : (b, 2) int64, only with ``return_edges``
        ``(parent, child)`` joint indices, 0-based, file order.
    """
    path = Path(path)
    text = _read_text(path, "TGF skeleton")
    blocks = [[]]
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("#"):
            blocks.append([])
        elif s:
            blocks[-1].append(s.split())
    if len(blocks) < 2:
        raise RigError(f"{path.name} is not a TGF file (no '#' between joints and bones).")
    try:
        rows = blocks[0]
        idx = [int(r[0]) for r in rows]
        C = np.array([[float(x) for x in r[1:4]] for r in rows])
        E = np.array([[int(r[0]), int(r[1])] for r in blocks[1]], dtype=np.int64).reshape(-1, 2)
    except (ValueError, IndexError):
        raise RigError(f"{path.name} has a line that is not 'index x y z' or 'a b'.") from None
    if C.ndim != 2 or C.shape[1] != 3:
        raise RigError(f"{path.name}'s joints need x, y and z.")
    if idx != list(range(1, len(idx) + 1)):
        raise RigError(f"{path.name}'s joints are not numbered 1, 2, 3...")
    E = E - 1
    if len(E) and (E.min() < 0 or E.max() >= len(C)):
        raise RigError(f"{path.name} has a bone to joint {int(E.max()) + 1}, but only {len(C)} joints.")
    P = np.full(len(C), -1, dtype=np.int64)
    for a, b in E:
        if P[b] >= 0:
            raise RigError(f"Joint {b + 1} in {path.name} has two parents ({P[b] + 1} and {a + 1}).")
        P[b] = a
    skeleton = Skeleton(C, P)
    return (skeleton, E) if return_edges else skeleton


def write_tgf(path, skeleton):
    """Write a skeleton as TGF (bones in child order)."""
    lines = [f"{i + 1} {x!r} {y!r} {z!r}" for i, (x, y, z) in enumerate(np.asarray(skeleton.J, float).tolist())]
    lines.append("#")
    lines += [f"{a + 1} {b + 1}" for a, b in skeleton.bones()]
    lines.append("#")
    Path(path).write_text("\n".join(lines) + "\n")


def read_dmat(path):
    """Read a libigl DMAT matrix (ASCII or binary).

    Returns
    -------
    M : (rows, cols) float64
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise RigError(f"Cannot read the matrix {path.name}: {exc.strerror or exc}.") from None
    nl = data.find(b"\n")
    try:
        cols, rows = (int(x) for x in data[:nl].split())
        if cols == 0 and rows == 0:  # binary: a second header line, then raw doubles
            nl2 = data.find(b"\n", nl + 1)
            cols, rows = (int(x) for x in data[nl + 1:nl2].split())
            values = np.frombuffer(data, dtype="<f8", count=rows * cols, offset=nl2 + 1)
        else:
            values = np.array(data[nl + 1:].split(), dtype=float)
    except ValueError:
        raise RigError(f"{path.name} is not a DMAT file (header 'cols rows', then the values).") from None
    if values.size != rows * cols:
        raise RigError(f"{path.name} says {rows} x {cols} but holds {values.size} values.")
    return values.reshape(cols, rows).T.copy()


def write_dmat(path, M, binary=False):
    """Write a matrix as libigl DMAT (ASCII by default)."""
    M = np.atleast_2d(np.asarray(M, dtype=float))
    rows, cols = M.shape
    if binary:
        Path(path).write_bytes(b"0 0\n" + f"{cols} {rows}\n".encode()
                               + M.T.astype("<f8").tobytes())
    else:
        Path(path).write_text(f"{cols} {rows}\n" + "\n".join(repr(float(x)) for x in M.T.ravel()) + "\n")
