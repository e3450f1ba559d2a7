"""BVH motion capture files (Biovision Hierarchy): read and write.

A BVH file has a ``HIERARCHY`` section (``ROOT``/``JOINT`` blocks with an
``OFFSET``, ``CHANNELS`` and children; ``End Site`` blocks with only an
offset) and a ``MOTION`` section (``Frames:``, ``Frame Time:``, then one line
of channel values per frame). Rotation channels are Euler angles in degrees,
applied in the order they are listed as intrinsic rotations: ``Zrotation
Yrotation Xrotation`` means ``R = Rz Ry Rx``. Any order per joint is accepted.
Position channels are added to the joint's offset.

Everything is checked before anything is built: a bad file raises
:class:`~creator_nb.errors.MotionFileError` naming the line.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from creator_nb.errors import AnimationError, MotionFileError
from creator_nb.model.motion import Motion
from creator_nb.io.atomic import write_atomic
from creator_nb.io.text import read_text

__all__ = ["read_bvh", "parse_bvh", "write_bvh"]

_ROT = {"xrotation": "X", "yrotation": "Y", "zrotation": "Z"}
_POS = {"xposition": 0, "yposition": 1, "zposition": 2}


class _Tokens:
    def __init__(self, text, source):
        self.items = []            # (token, line number)
        self.source = source
        self.lines = text.splitlines()
        self.motion_line = None
        for no, line in enumerate(self.lines, start=1):
            if line.strip().upper() == "MOTION":
                self.motion_line = no
                self.items.append(("MOTION", no))
                break
            for tok in line.replace("{", " { ").replace("}", " } ").split():
                self.items.append((tok, no))
        self.pos = 0

    def error(self, msg, line=None, hint=""):
        line = self.items[min(self.pos, len(self.items) - 1)][1] if line is None and self.items else line
        return MotionFileError(f"{self.source}, line {line}: {msg}",
                               hint or "Check the file is a BVH file (HIERARCHY ... MOTION ...).")

    def peek(self):
        return self.items[self.pos][0] if self.pos < len(self.items) else None

    def next(self, what="more"):
        if self.pos >= len(self.items):
            last = self.items[-1][1] if self.items else 1
            raise self.error(f"the file ends where {what} was expected.", last)
        tok = self.items[self.pos]
        self.pos += 1
        return tok

    def expect(self, word):
        tok, line = self.next(repr(word))
        if tok.upper() != word.upper():
            raise self.error(f"expected {word!r}, found {tok!r}.", line)
        return line

    def number(self, what):
        tok, line = self.next(what)
        try:
            v = float(tok)
        except ValueError:
            raise self.error(f"{what}: {tok!r} is not a number.", line) from None
        if not np.isfinite(v):
            raise self.error(f"{what} is {tok!r}, not a finite number.", line)
        return v


#: Most joints a BVH hierarchy may hold (motion-capture skeletons have tens to a few hundred).
MAX_JOINTS = 10_000


def _open_joint(tk, joints, parent):
    """Read a joint's name and ``{``; append it to ``joints``; return its index."""
    tok, line = tk.next("a joint name")
    name = tok
    # joint names may contain spaces in some exporters: join until '{'
    while tk.peek() not in (None, "{"):
        name += " " + tk.next()[0]
    if any(j["name"] == name for j in joints):
        raise tk.error(f"joint name {name!r} is used twice.", line, "Give every joint its own name.")
    if len(joints) >= MAX_JOINTS:
        raise tk.error(f"the hierarchy has more than {MAX_JOINTS} joints.", line,
                       "A motion-capture skeleton has tens to a few hundred joints: check the file.")
    tk.expect("{")
    joints.append({"name": name, "parent": parent, "offset": None, "channels": [], "line": line,
                   "end": None})
    return len(joints) - 1


def _parse_hierarchy(tk, joints):
    """Read the ROOT block and every joint nested in it, depth first, with an explicit stack
    (a hierarchy nested thousands deep is read like a flat one, without recursion)."""
    stack = [_open_joint(tk, joints, -1)]
    while stack:
        me = stack[-1]
        joint = joints[me]
        name = joint["name"]
        tok, line = tk.next("'}'")
        key = tok.upper()
        if key == "OFFSET":
            joint["offset"] = [tk.number("an OFFSET value") for _ in range(3)]
        elif key == "CHANNELS":
            cnt_tok, cnt_line = tk.next("a channel count")
            try:
                count = int(cnt_tok)
            except ValueError:
                raise tk.error(f"CHANNELS needs a count, found {cnt_tok!r}.", cnt_line) from None
            if not 0 <= count <= 6:
                raise tk.error(f"CHANNELS {count}: a joint has at most 6 channels.", cnt_line)
            chans = []
            while tk.peek() is not None and tk.peek().lower() in {**_ROT, **_POS}:
                chans.append(tk.next()[0].lower())
            if len(chans) != count:
                nxt = tk.peek()
                raise tk.error(f"joint {name!r} declares CHANNELS {count} but lists {len(chans)} "
                               f"channel names" + (f" (then {nxt!r})" if nxt else "") + ".", cnt_line,
                               "Channel names are Xposition Yposition Zposition Xrotation "
                               "Yrotation Zrotation.")
            if len(set(chans)) != len(chans):
                raise tk.error(f"joint {name!r} lists a channel twice.", cnt_line)
            joint["channels"] = chans
        elif key == "JOINT":
            if joint["offset"] is None:
                raise tk.error(f"joint {name!r} has no OFFSET before its children.", line)
            stack.append(_open_joint(tk, joints, me))
        elif key == "END":
            tk.expect("Site")
            tk.expect("{")
            tk.expect("OFFSET")
            end = [tk.number("an End Site OFFSET value") for _ in range(3)]
            tk.expect("}")
            joint["end"] = end
        elif key == "}":
            if joint["offset"] is None:
                raise tk.error(f"joint {name!r} has no OFFSET.", joint["line"])
            stack.pop()
        elif key == "MOTION":
            raise tk.error("the HIERARCHY ends before every '{' is closed.", line,
                           "Each ROOT, JOINT and End Site block needs its closing '}'.")
        else:
            raise tk.error(f"unknown keyword {tok!r} in joint {name!r}.", line,
                           "A joint holds OFFSET, CHANNELS, JOINT, End Site and '}'.")


def parse_bvh(text: str, source="BVH") -> Motion:
    """Parse BVH text into a :class:`~creator_nb.model.motion.Motion`.

    Parameters
    ----------
    text : str
    source : str
        Name used in error messages (the file name).

    Returns
    -------
    Motion
    """
    tk = _Tokens(text, source)
    if not tk.items:
        raise MotionFileError(f"{source} is empty.", "Choose a BVH file.")
    tk.expect("HIERARCHY")
    joints = []
    tok, line = tk.next("ROOT")
    if tok.upper() != "ROOT":
        raise tk.error(f"expected ROOT, found {tok!r}.", line)
    _parse_hierarchy(tk, joints)
    tok, line = tk.next("MOTION")
    if tok.upper() == "ROOT":
        raise tk.error("the file has a second ROOT; only one skeleton per file is supported.", line)
    if tok != "MOTION":
        raise tk.error(f"unknown keyword {tok!r} after the hierarchy; expected MOTION.", line)

    # ---- MOTION section, line by line
    lines = tk.lines
    no = tk.motion_line  # 1-based line of MOTION; following lines are lines[no:]
    body = [(i + 1, lines[i].strip()) for i in range(no, len(lines)) if lines[i].strip()]
    if len(body) < 2:
        raise MotionFileError(f"{source}, line {no}: MOTION needs 'Frames:' and 'Frame Time:' lines.",
                              "Add 'Frames: n' and 'Frame Time: seconds'.")
    (fl, ftext), (tl, ttext) = body[0], body[1]
    if not ftext.lower().startswith("frames:"):
        raise MotionFileError(f"{source}, line {fl}: expected 'Frames: n', found {ftext[:40]!r}.")
    try:
        n_frames = int(ftext.split(":", 1)[1])
    except ValueError:
        raise MotionFileError(f"{source}, line {fl}: the frame count is not a whole number.") from None
    if n_frames <= 0:
        raise MotionFileError(f"{source}, line {fl}: the file has {n_frames} frames.",
                              "A motion needs at least one frame.")
    if not ttext.lower().replace(" ", "").startswith("frametime:"):
        raise MotionFileError(f"{source}, line {tl}: expected 'Frame Time: seconds', found "
                              f"{ttext[:40]!r}.")
    try:
        frame_time = float(ttext.split(":", 1)[1])
    except ValueError:
        raise MotionFileError(f"{source}, line {tl}: the frame time is not a number.") from None
    if not (np.isfinite(frame_time) and frame_time > 0):
        raise MotionFileError(f"{source}, line {tl}: frame time {frame_time!r} must be a positive "
                              "number of seconds.")
    n_chan = sum(len(j["channels"]) for j in joints)
    frames = body[2:]
    if len(frames) != n_frames:
        where = frames[-1][0] if frames else tl
        raise MotionFileError(f"{source}, line {where}: 'Frames: {n_frames}' but the file has "
                              f"{len(frames)} frame lines.", "Fix the frame count or the data.")
    data = np.empty((n_frames, n_chan))
    for f, (lno, ltext) in enumerate(frames):
        vals = ltext.split()
        if len(vals) != n_chan:
            raise MotionFileError(f"{source}, line {lno}: frame {f} has {len(vals)} values; the "
                                  f"hierarchy's channels need {n_chan}.",
                                  "Each frame line holds one value per channel.")
        try:
            row = np.array([float(v) for v in vals])
        except ValueError:
            bad = next(v for v in vals if not _is_float(v))
            raise MotionFileError(f"{source}, line {lno}: {bad!r} is not a number.") from None
        if not np.all(np.isfinite(row)):
            c = int(np.flatnonzero(~np.isfinite(row))[0])
            raise MotionFileError(f"{source}, line {lno}: channel {c} of frame {f} is {vals[c]!r}, "
                                  "not a finite number.", "Repair or drop that frame.")
        data[f] = row

    # ---- build
    k = len(joints)
    rotations = np.tile([0.0, 0.0, 0.0, 1.0], (n_frames, k, 1))
    translations = np.zeros((n_frames, k, 3))
    root_translation = np.zeros((n_frames, 3))
    col = 0
    for j, jt in enumerate(joints):
        axes, rcols = "", []
        for c in jt["channels"]:
            if c in _ROT:
                axes += _ROT[c]
                rcols.append(col)
            else:
                target = root_translation if jt["parent"] < 0 else translations[:, j]
                target[:, _POS[c]] = data[:, col]
            col += 1
        if axes:
            rotations[:, j] = Rotation.from_euler(axes, data[:, rcols], degrees=True).as_quat()
    try:
        return Motion(names=[jt["name"] for jt in joints], parents=[jt["parent"] for jt in joints],
                      offsets=[jt["offset"] for jt in joints], frame_time=frame_time,
                      rotations=rotations, root_translation=root_translation,
                      translations=translations,
                      end_sites={j: np.array(jt["end"]) for j, jt in enumerate(joints)
                                 if jt["end"] is not None})
    except AnimationError as exc:
        raise MotionFileError(f"{source}: {exc.message}", exc.hint) from None


def _is_float(v):
    try:
        float(v)
        return True
    except ValueError:
        return False


def read_bvh(path) -> Motion:
    """Read a BVH motion capture file.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Motion
        ``names`` (End Sites excluded), ``parents``, ``offsets``,
        ``frame_time``, ``n_frames``, ``rotations (n_frames, k, 4)`` local
        quaternions, ``root_translation (n_frames, 3)``, and
        ``world_positions() -> (n_frames, k, 3)`` in the file's units.

    Raises
    ------
    MotionFileError
        The file is missing or malformed; the message names the line.
    """
    path = Path(path)
    text = read_text(path, "a BVH file", MotionFileError)
    return parse_bvh(text, source=path.name)


def write_bvh(motion: Motion, path, order="ZYX", precision=6):
    """Write a motion as BVH, atomically.

    BVH nests joints, so the file lists them depth-first from the root (the
    motion's own order when it is already depth-first, as read from BVH).

    Parameters
    ----------
    motion : Motion
    path : str or os.PathLike
    order : str
        Rotation channel order for every joint, e.g. ``'ZYX'`` or ``'XYZ'``.
    precision : int
        Decimal places.

    Returns
    -------
    pathlib.Path
    """
    order = order.upper()
    if sorted(order) != ["X", "Y", "Z"]:
        raise AnimationError(f"rotation order {order!r} must be a permutation of 'XYZ'.")
    kids = {j: [] for j in range(motion.n_joints)}
    for c, p in enumerate(motion.parents):
        if p >= 0:
            kids[int(p)].append(c)
    has_pos = np.any(motion.translations != 0, axis=(0, 2))
    rot_names = " ".join(f"{a}rotation" for a in order)
    out = ["HIERARCHY"]
    fmt = f"{{:.{precision}f}}"

    root = int(np.flatnonzero(motion.parents < 0)[0])
    order_of = []          # joints depth first, as the file lists them (no recursion: any depth)
    todo = [(root, 0, False)]
    while todo:
        j, depth, closing = todo.pop()
        ind = "\t" * depth
        if closing:
            if j in motion.end_sites:
                out.extend([f"{ind}\tEnd Site", f"{ind}\t{{",
                            f"{ind}\t\tOFFSET " + " ".join(fmt.format(v) for v in motion.end_sites[j]),
                            f"{ind}\t}}"])
            out.append(f"{ind}}}")
            continue
        order_of.append(j)
        head = "ROOT" if motion.parents[j] < 0 else "JOINT"
        out.append(f"{ind}{head} {motion.names[j]}")
        out.append(f"{ind}{{")
        out.append(f"{ind}\tOFFSET " + " ".join(fmt.format(v) for v in motion.offsets[j]))
        if motion.parents[j] < 0 or has_pos[j]:
            out.append(f"{ind}\tCHANNELS 6 Xposition Yposition Zposition {rot_names}")
        else:
            out.append(f"{ind}\tCHANNELS 3 {rot_names}")
        todo.append((j, depth, True))
        todo.extend((c, depth + 1, False) for c in reversed(kids[j]))
    eul = Rotation.from_quat(motion.rotations.reshape(-1, 4)).as_euler(order, degrees=True).reshape(
        motion.n_frames, motion.n_joints, 3)
    out += ["MOTION", f"Frames: {motion.n_frames}", f"Frame Time: {motion.frame_time:.8f}"]
    for f in range(motion.n_frames):
        row = []
        for j in order_of:
            if motion.parents[j] < 0:
                row += list(motion.root_translation[f])
            elif has_pos[j]:
                row += list(motion.translations[f, j])
            row += list(eul[f, j])
        out.append(" ".join(fmt.format(v) for v in row))
    return write_atomic(path, "\n".join(out) + "\n", MotionFileError)
