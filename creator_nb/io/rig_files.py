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
from creator_nb.io.text import read_text
from creator_nb.model.skeleton import Skeleton

__all__ = ["read_char_cfg", "read_tgf", "write_tgf", "read_dmat", "write_dmat"]


#: Largest rig file read (bytes): a skeleton of a thousand joints takes a few tens of kilobytes.
MAX_RIG_FILE_BYTES = 16 * 2**20
#: How far outside its picture (in picture sizes) a char_cfg joint may lie: a foot drawn off the
#: sheet is fine, a joint a million pixels away is a broken file.
CFG_MARGIN = 1.0


def _read_text(path, what):
    return read_text(path, f"a {what}", RigError, max_bytes=MAX_RIG_FILE_BYTES)


def _yaml_without_aliases(text, name):
    """``yaml.safe_load`` that refuses anchors and aliases: a char_cfg needs none, and a chain of
    aliases expands to gigabytes once numpy reads it."""
    import yaml

    class _NoAliases(yaml.SafeLoader):
        def compose_node(self, parent, index):
            if self.check_event(yaml.AliasEvent):
                event = self.peek_event()
                raise RigError(f"{name} uses a YAML alias (*{event.anchor}, line {event.start_mark.line + 1}); "
                               "a character file lists its joints plainly.",
                               "Write each joint's name, parent and loc out in full.")
            return super().compose_node(parent, index)

    try:
        return yaml.load(text, Loader=_NoAliases)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        raise RigError(f"{name} is not valid YAML: {exc}.") from None


def _loc(value):
    """``[x, y]`` of two finite numbers (YAML 1.1 reads ``1e9`` as a string: numeric strings count), or None."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        return None
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float, str)) or (isinstance(v, str) and len(v) > 40):
            return None
        try:
            out.append(float(v))
        except ValueError:
            return None
    loc = np.array(out)
    return loc if np.isfinite(loc).all() else None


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
    path = Path(path)
    text = _read_text(path, "character file")
    cfg = _yaml_without_aliases(text, path.name)
    if not isinstance(cfg, dict) or not isinstance(cfg.get("skeleton"), list) or not cfg["skeleton"]:
        raise RigError(f"{path.name} has no 'skeleton' list.",
                       "An AnimatedDrawings char_cfg.yaml lists joints as {name, parent, loc}.")
    names, parents, locs = [], [], []
    for i, j in enumerate(cfg["skeleton"]):
        if not isinstance(j, dict) or "name" not in j or "loc" not in j:
            raise RigError(f"Joint {i + 1} of {path.name} needs a name and a loc.")
        loc = _loc(j["loc"])
        if loc is None:
            raise RigError(f"Joint {str(j['name'])[:40]!r} in {path.name} has loc {str(j['loc'])[:60]}; "
                           "expected [x, y], two finite numbers.")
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
    size = []
    for key in ("width", "height"):
        v = cfg.get(key)
        if v is None:
            continue
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not np.isfinite(v) or v <= 0:
            raise RigError(f"{path.name} has {key} {str(v)[:40]}; expected a positive number of pixels.")
        size.append(float(v))
    if len(size) == 2:
        w, h = size
        lo, hi = np.array([-CFG_MARGIN * w, -CFG_MARGIN * h]), np.array([(1 + CFG_MARGIN) * w, (1 + CFG_MARGIN) * h])
        out = np.flatnonzero(np.any((J[:, :2] < lo) | (J[:, :2] > hi), axis=1))
        if len(out):
            i = int(out[0])
            raise RigError(f"Joint {names[i]!r} in {path.name} is at ({J[i, 0]:.4g}, {J[i, 1]:.4g}) px, far outside "
                           f"the {w:.0f} x {h:.0f} px picture ({len(out)} joint(s) are).",
                           "Joint locations are pixels of the texture: check the file's width, height and locs.")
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
    bad = np.flatnonzero(~np.isfinite(C).all(axis=1))
    if len(bad):
        raise RigError(f"Joint {int(bad[0]) + 1} of {path.name} is at {' '.join(rows[bad[0]][1:4])}: not a finite "
                       "point.", "Every joint needs three finite coordinates.")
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
    not_dmat = RigError(f"{path.name} is not a DMAT file (header 'cols rows', then the values).")

    def sizes(line):
        try:
            cols, rows = (int(x) for x in line.split())
        except ValueError:
            raise not_dmat from None
        if cols < 0 or rows < 0:
            raise RigError(f"{path.name} says its matrix is {rows} x {cols}: sizes cannot be negative.")
        return cols, rows

    nl = data.find(b"\n")
    cols, rows = sizes(data[:nl])
    if cols == 0 and rows == 0:  # binary: a second header line, then raw doubles
        nl2 = data.find(b"\n", nl + 1)
        cols, rows = sizes(data[nl + 1:nl2])
        have = (len(data) - nl2 - 1) // 8
        if rows * cols != have:
            raise RigError(f"{path.name} says {rows} x {cols} but holds {have} values.")
        values = np.frombuffer(data, dtype="<f8", count=have, offset=nl2 + 1)
    else:
        words = data[nl + 1:].split()
        if rows * cols != len(words):
            raise RigError(f"{path.name} says {rows} x {cols} but holds {len(words)} values.")
        try:
            values = np.array(words, dtype=float)
        except ValueError:
            raise not_dmat from None
    if not np.isfinite(values).all():
        raise RigError(f"{path.name} holds values that are not finite numbers (NaN or infinity).")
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
