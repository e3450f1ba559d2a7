"""Scene files: one zip holding ``scene.json``, one ``.npy`` per array and PNG images.

What is stored is declared once, by the ``stored`` tag on the traits of
:class:`~creator_nb.model.stored.Stored` classes (the scene, its models, and any
stored object they hold); this module walks those traits and needs no list of
its own. No pickle anywhere: JSON for structure, ``.npy`` (read with
``allow_pickle=False``) for arrays, PNG (lossless, via Pillow) for images.
Saving then loading gives back the same scene, bit for bit.

Reading is bounded: only the members the manifest names are read, and every
member's declared size (zip entry, ``.npy`` header, PNG header) is checked
against :data:`LIMITS` before anything is decoded, so a damaged or hostile file
gives a :class:`~creator_nb.errors.SceneFileError` instead of a memory blow-up.

Format 1 (``arrays.npz`` plus a fixed list of scene traits) still opens.

This module knows no stored class by import: like every class a file names, the scene's
classes are found by name in the registry of :mod:`creator_nb.model.stored` (importing
:data:`SCENE_MODULE` on first use), so :mod:`creator_nb.model.scene` can import this module
for ``Scene.save`` / ``Scene.load`` without an import cycle.
"""
from __future__ import annotations

import importlib
import io
import json
import math
import os
import re
import tempfile
import warnings
import zipfile
from pathlib import Path

import numpy as np
from PIL import Image

from creator_nb.constants import MAX_IMAGE_PIXELS
from creator_nb.errors import CreatorError, SceneFileError
from creator_nb.model.stored import Stored, stored_class, value_codec, value_codec_for

__all__ = ["save_scene", "load_scene", "FORMAT_VERSION", "LIMITS", "SCENE_MODULE"]

FORMAT_VERSION = 2

#: Caps on what a scene file may ask the reader to allocate.
LIMITS = {
    "json_bytes": 64 * 2**20,       # scene.json
    "array_bytes": 1024 * 2**20,    # one array
    "total_bytes": 4096 * 2**20,    # all arrays and images together, decoded
    "image_pixels": MAX_IMAGE_PIXELS,    # one PNG
    "members": 100_000,             # arrays and images named by the manifest
}

_HINT_OPEN = "Open a file saved with Scene.save."
#: Share of the memory the machine has free that one scene file may take, decoded.
MEMORY_SHARE = 0.5


def available_memory() -> int | None:
    """Bytes of memory the machine can give now (Linux ``MemAvailable``), or None where unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def _size_text(nbytes: float) -> str:
    return f"{nbytes / 2**30:.1f} GB" if nbytes >= 2**30 else f"{nbytes / 2**20:,.0f} MB"

#: The module of the scene's classes (``Scene``, ``Model``, ``Stroke``), which format 1 files
#: do not name and the top level of every file must be.
SCENE_MODULE = "creator_nb.model.scene"


# -- encoding -------------------------------------------------------------------
class _Writer:
    def __init__(self):
        self.arrays: dict[str, np.ndarray] = {}
        self.images: dict[str, np.ndarray] = {}
        self.written: dict[int, int] = {}   # id(stored object) -> its number in the file
        self._keep: list = []               # the objects numbered, so their ids stay theirs

    def encode(self, value, where: str, png: bool = False):
        if png and isinstance(value, np.ndarray):
            key = f"images/{len(self.images)}.png"
            self.images[key] = value
            return {"$": "png", "key": key}
        if isinstance(value, Stored):
            # an object held in two places (a model in scene.models and in scene.drawing) is
            # written once; later places refer to it, and loading gives back one shared object
            if id(value) in self.written:
                return {"$": "ref", "id": self.written[id(value)]}
            self.written[id(value)] = number = len(self.written)
            self._keep.append(value)
            return {"$": "stored", "id": number, "class": type(value).__name__, "module": type(value).__module__,
                    "traits": {name: self.encode(getattr(value, name), f"{where}.{name}", tag == "png")
                               for name, tag in type(value).stored_traits().items()}}
        if isinstance(value, np.ndarray):
            if value.dtype == object:
                raise SceneFileError(f"{where} is an array of Python objects, which scene files do not store.",
                                     "Store numeric arrays only.")
            key = f"arrays/{len(self.arrays)}.npy"
            self.arrays[key] = value
            return {"$": "array", "key": key}
        if isinstance(value, np.generic):
            return value.item()
        if value is None or isinstance(value, (bool, int, float, str)):
            return value
        if isinstance(value, tuple):
            return {"$": "tuple", "items": [self.encode(v, f"{where}[{i}]") for i, v in enumerate(value)]}
        if isinstance(value, list):
            return [self.encode(v, f"{where}[{i}]") for i, v in enumerate(value)]
        if isinstance(value, dict):
            bad = [k for k in value if not isinstance(k, str)]
            if bad:
                raise SceneFileError(f"{where} has a key {bad[0]!r} that is not a string; "
                                     "scene files store dicts with string keys only.",
                                     "Use string keys in meta and clips.")
            items = {k: self.encode(v, f"{where}[{k!r}]") for k, v in value.items()}
            return {"$": "dict", "items": items} if "$" in value else items
        codec = value_codec_for(value)
        if codec is not None:
            name, encode = codec
            return {"$": "value", "name": name, "data": self.encode(encode(value), where)}
        raise SceneFileError(f"{where} holds a {type(value).__name__}, which cannot be saved "
                             "in a scene file (it is not JSON, an array or a stored object).",
                             "Keep only numbers, strings, lists, dicts and arrays in meta and clips.")


def _png(arr: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(arr, dtype=np.uint8), "RGBA").save(buf, format="PNG")
    return buf.getvalue()


def _npy(arr: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.asarray(arr), allow_pickle=False)
    return buf.getvalue()


def _default_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def save_scene(scene: Stored, path) -> Path:
    """Write ``scene`` to ``path`` atomically (a temporary file beside it, then a rename).

    An existing file keeps its permission bits; a symbolic link stays a link
    and its target is replaced. On any failure the old file is untouched and
    no temporary file is left behind.

    Parameters
    ----------
    scene : creator_nb.model.scene.Scene
    path : str or pathlib.Path

    Returns
    -------
    pathlib.Path
        The path written (``path`` itself, also when it is a link).

    Raises
    ------
    SceneFileError
        When the scene holds something that cannot be stored, or the place
        cannot be written.
    """
    path = Path(path)
    writer = _Writer()
    doc = {"format": "creator_nb-scene", "version": FORMAT_VERSION, "scene": writer.encode(scene, "scene")}
    try:
        text = json.dumps(doc, indent=1)
    except (TypeError, ValueError) as exc:
        raise SceneFileError(f"The scene holds something that cannot be saved as JSON ({exc}).",
                             "Keep only numbers, strings, lists and dicts in meta and clips.") from None
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    parent = target.parent
    if parent.exists() and not parent.is_dir():
        raise SceneFileError(f"Cannot save to {path}: {parent} is a file, not a folder.",
                             "Choose a file name inside a folder.")
    if target.is_dir():
        raise SceneFileError(f"Cannot save to {path}: it is a folder.", "Give a file name such as my_scene.creator.zip.")
    try:
        parent.mkdir(parents=True, exist_ok=True)
        mode = (target.stat().st_mode & 0o7777) if target.exists() else _default_mode()
        fd, tmp = tempfile.mkstemp(dir=parent, prefix=f".{target.name}.", suffix=".tmp")
    except OSError as exc:
        raise SceneFileError(f"Could not write {path}: {exc.strerror or exc}.",
                             "Check the folder exists and you may write there.") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            with zipfile.ZipFile(fh, "w", zipfile.ZIP_DEFLATED) as z:
                z.writestr("scene.json", text)
                for key, arr in writer.arrays.items():
                    z.writestr(key, _npy(arr))
                for key, img in writer.images.items():
                    z.writestr(key, _png(img), compress_type=zipfile.ZIP_STORED)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise SceneFileError(f"Could not write {path}: {exc.strerror or exc}.",
                                 "Check the folder exists, has room, and you may write there.") from None
        raise
    return path


# -- decoding -------------------------------------------------------------------
class _Reader:
    """Reads the members a manifest names, checking declared sizes first."""

    def __init__(self, z: zipfile.ZipFile, path: Path):
        self.z = z
        self.path = path
        self.total = 0
        self.count = 0
        self.objects: dict[int, Stored] = {}
        self._decoded: dict[str, np.ndarray] = {}   # a member named many times is decoded once

    def plan(self, manifest) -> None:
        """Before anything is decoded: every array and image the manifest names, counted with all
        its references, against :data:`LIMITS` and the memory the machine has free."""
        refs: dict[tuple, int] = {}
        todo = [manifest]
        while todo:
            v = todo.pop()
            if isinstance(v, list):
                todo.extend(v)
            elif isinstance(v, dict):
                kind = v.get("$")
                if kind in ("array", "png") and isinstance(v.get("key"), str):
                    refs[(kind, v["key"])] = refs.get((kind, v["key"]), 0) + 1
                else:
                    todo.extend(v.values())
        if len(refs) > LIMITS["members"] or sum(refs.values()) > 10 * LIMITS["members"]:
            raise SceneFileError(f"{self.path} names more than {LIMITS['members']:,} arrays and images.", _HINT_OPEN)
        sizes = {key: self._declared(*key) for key in refs}
        total = sum(size * refs[key] for key, size in sizes.items())   # each model holds its own copy
        biggest = max(sizes, key=lambda key: sizes[key] * refs[key]) if sizes else None
        free = available_memory()
        cap = LIMITS["total_bytes"] if free is None else min(LIMITS["total_bytes"], int(MEMORY_SHARE * free))
        if total > cap:
            n = refs[biggest]
            raise SceneFileError(
                f"{self.path} would take {_size_text(total)} once opened, more than "
                + (f"the {_size_text(cap)} this machine can give it now" if cap < LIMITS["total_bytes"]
                   else f"the {_size_text(cap)} a scene file may take")
                + f"; the largest part is {biggest[1]} ({_size_text(sizes[biggest])}"
                + (f", named {n} times)." if n > 1 else ")."),
                "The file is damaged or too large for this machine: open it where more memory is free.")

    def _declared(self, kind: str, key: str) -> int:
        """Decoded bytes of one member, from its header alone."""
        info = self._info(key)
        self.count -= 1      # counted again when it is decoded
        with self.z.open(info) as fh:
            if kind == "array":
                try:
                    version = np.lib.format.read_magic(fh)
                    read = {(1, 0): np.lib.format.read_array_header_1_0,
                            (2, 0): np.lib.format.read_array_header_2_0}.get(version)
                    if read is None:
                        raise ValueError(version)
                    shape, _, dtype = read(fh)
                except Exception:
                    raise SceneFileError(f"{self.path}: {key} is not an array this reader knows.", _HINT_OPEN) from None
                return math.prod(shape) * dtype.itemsize
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", Image.DecompressionBombWarning)
                    with Image.open(fh) as img:
                        w, h = img.size
            except Exception:
                raise SceneFileError(f"{self.path}: {key} is not a readable PNG.", "Open another copy of the scene.") from None
            if w * h > LIMITS["image_pixels"]:
                raise SceneFileError(f"{self.path}: {key} is a {w}×{h} image, larger than the "
                                     f"{LIMITS['image_pixels']:,} pixels a scene file may hold.", "Use a smaller texture.")
            return w * h * 4

    def _info(self, name: str) -> zipfile.ZipInfo:
        if not isinstance(name, str):
            raise SceneFileError(f"{self.path} is damaged: a member name is {name!r}.", _HINT_OPEN)
        self.count += 1
        if self.count > LIMITS["members"]:
            raise SceneFileError(f"{self.path} names more than {LIMITS['members']:,} arrays and images.", _HINT_OPEN)
        try:
            return self.z.getinfo(name)
        except KeyError:
            raise SceneFileError(f"{self.path} is damaged: it names {name!r} but does not hold it.",
                                 "Open another copy of the scene.") from None

    def _charge(self, nbytes: int, what: str) -> None:
        if nbytes > LIMITS["array_bytes"]:
            raise SceneFileError(f"{self.path} declares {what} of {nbytes / 2**20:,.0f} MB, more than the "
                                 f"{LIMITS['array_bytes'] / 2**20:,.0f} MB a scene file may hold in one piece.",
                                 "The file is damaged or not made by creator_nb.")
        self.total += nbytes
        if self.total > LIMITS["total_bytes"]:
            raise SceneFileError(f"{self.path} declares more than {LIMITS['total_bytes'] / 2**30:.0f} GB of data.",
                                 "The file is damaged or not made by creator_nb.")

    def array(self, name: str) -> np.ndarray:
        if isinstance(name, str) and ("array", name) in self._decoded:
            return self._decoded[("array", name)]
        info = self._info(name)
        with self.z.open(info) as fh:
            out = self._decoded[("array", name)] = self._npy(fh, info.file_size, name)
        return out

    def _npy(self, fh, declared: int, name: str) -> np.ndarray:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(fh)
        elif version == (2, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(fh)
        else:
            raise SceneFileError(f"{self.path}: {name} has an unknown array format {version}.", _HINT_OPEN)
        if dtype.hasobject:
            raise SceneFileError(f"{self.path}: {name} holds Python objects; scene files never do.", _HINT_OPEN)
        nbytes = math.prod(shape) * dtype.itemsize
        if nbytes > declared:
            raise SceneFileError(f"{self.path} is damaged: {name} declares {nbytes:,} bytes "
                                 f"but holds {declared:,}.", "Open another copy of the scene.")
        self._charge(nbytes, f"an array {tuple(shape)}")
        data = fh.read(nbytes)
        if len(data) != nbytes:
            raise SceneFileError(f"{self.path} is damaged: {name} is cut short.", "Open another copy of the scene.")
        arr = np.frombuffer(data, dtype=dtype)
        arr = arr.reshape(shape[::-1]).T if fortran else arr.reshape(shape)
        return arr.copy()

    def image(self, name: str) -> np.ndarray:
        if isinstance(name, str) and ("png", name) in self._decoded:
            return self._decoded[("png", name)]
        out = self._decoded[("png", name)] = self._image(name)
        return out

    def _image(self, name: str) -> np.ndarray:
        info = self._info(name)
        if info.file_size > LIMITS["array_bytes"]:
            self._charge(info.file_size, "an image file")
        with self.z.open(info) as fh:
            data = fh.read(info.file_size)
        try:
            with warnings.catch_warnings():   # the size is checked here, against LIMITS
                warnings.simplefilter("ignore", Image.DecompressionBombWarning)
                img = Image.open(io.BytesIO(data))
            with img:
                w, h = img.size
                if w * h > LIMITS["image_pixels"]:
                    raise SceneFileError(f"{self.path}: {name} is a {w}×{h} image, larger than the "
                                         f"{LIMITS['image_pixels']:,} pixels a scene file may hold.",
                                         "Use a smaller texture.")
                self._charge(w * h * 4, f"a {w}×{h} image")
                return np.asarray(img.convert("RGBA"))
        except CreatorError:
            raise
        except Exception as exc:
            raise SceneFileError(f"{self.path}: {name} is not a readable PNG ({type(exc).__name__}: {exc}).",
                                 "Open another copy of the scene.") from None

    # the manifest's values
    def decode(self, value, where: str):
        if isinstance(value, list):
            return [self.decode(v, f"{where}[{i}]") for i, v in enumerate(value)]
        if not isinstance(value, dict):
            return value
        kind = value.get("$")
        if kind is None:
            return {k: self.decode(v, f"{where}[{k!r}]") for k, v in value.items()}
        if kind == "array":
            return self.array(value["key"])
        if kind == "png":
            return self.image(value["key"])
        if kind == "tuple":
            return tuple(self.decode(v, f"{where}[{i}]") for i, v in enumerate(value["items"]))
        if kind == "dict":
            return {k: self.decode(v, f"{where}[{k!r}]") for k, v in value["items"].items()}
        if kind == "value":
            codec = value_codec(value["name"])
            if codec is None:
                raise SceneFileError(f"{self.path}: {where} is a {value['name']!r}, which this creator_nb "
                                     "does not know.", "Update creator_nb to open it.")
            return codec[2](self.decode(value["data"], where))
        if kind == "ref":
            try:
                return self.objects[value["id"]]
            except (KeyError, TypeError):
                raise SceneFileError(f"{self.path} is damaged: {where} refers to object {value.get('id')!r}, "
                                     "which comes nowhere before it.", "Open another copy of the scene.") from None
        if kind == "stored":
            cls = _stored_class(value.get("class"), value.get("module"))
            if cls is None:
                raise SceneFileError(f"{self.path}: {where} is a {value.get('class')!r}, which this "
                                     "creator_nb does not know.", "Update creator_nb to open it.")
            obj = cls()
            if "id" in value:
                self.objects[value["id"]] = obj
            traits = value.get("traits", {})
            state = {k: self.decode(v, f"{where}.{k}") for k, v in traits.items()}
            obj.set_stored_state(state)
            return obj
        raise SceneFileError(f"{self.path} is damaged: unknown entry {kind!r} at {where}.", _HINT_OPEN)


_MODULE = re.compile(r"^creator_nb(\.[A-Za-z_][A-Za-z0-9_]*)*$")


def _stored_class(name, module):
    cls = stored_class(name) if isinstance(name, str) else None
    if cls is None and isinstance(module, str) and _MODULE.match(module):
        try:  # only modules of this package, so a file cannot make us import anything else
            importlib.import_module(module)
        except ImportError:
            return None
        cls = stored_class(name)
    return cls


def _scene_class(name: str) -> type:
    """``Scene`` or ``Model`` of :data:`SCENE_MODULE`, found like any class a file names."""
    cls = _stored_class(name, SCENE_MODULE)
    if cls is None:   # only when the package itself is broken
        raise SceneFileError(f"creator_nb has no stored class {name!r} in {SCENE_MODULE}.",
                             "Reinstall creator_nb.")
    return cls


def load_scene(path) -> Stored:
    """Read a scene written by :func:`save_scene`.

    Raises
    ------
    SceneFileError
        When the file is missing, not a scene file, damaged, or asks for more
        memory than :data:`LIMITS` allow.
    """
    path = Path(path)
    if not path.exists():
        raise SceneFileError(f"There is no file {path}.", "Check the name and folder.")
    if path.is_dir():
        raise SceneFileError(f"{path} is a folder, not a scene file.", "Choose a .creator.zip file.")
    try:
        with zipfile.ZipFile(path) as z:
            reader = _Reader(z, path)
            try:
                info = z.getinfo("scene.json")
            except KeyError:
                raise SceneFileError(f"{path} is not a creator_nb scene file (it has no scene.json).",
                                     _HINT_OPEN) from None
            if info.file_size > LIMITS["json_bytes"]:
                raise SceneFileError(f"{path}: its scene.json is {info.file_size / 2**20:,.0f} MB, "
                                     "more than a scene file ever needs.", "The file is damaged.")
            doc = json.loads(z.read(info))
            if not isinstance(doc, dict) or doc.get("format") != "creator_nb-scene":
                raise SceneFileError(f"{path} is not a creator_nb scene file.", _HINT_OPEN)
            version = doc.get("version")
            if isinstance(version, bool) or not isinstance(version, int):
                raise SceneFileError(f"{path} is damaged: its format version is {version!r}, not a whole number.",
                                     "Open another copy of the scene.")
            if version > FORMAT_VERSION:
                raise SceneFileError(f"{path} was written by a newer creator_nb (format {version}).",
                                     "Update creator_nb to open it.")
            if version < 1:
                raise SceneFileError(f"{path} has an unknown format version {version}.", _HINT_OPEN)
            if version > 1:
                reader.plan(doc["scene"])
            scene = _load_v1(z, reader, doc) if version == 1 else reader.decode(doc["scene"], "scene")
            if not isinstance(scene, _scene_class("Scene")):
                raise SceneFileError(f"{path} is damaged: it holds no scene.", "Open another copy of the scene.")
            return scene
    except CreatorError:
        raise
    except MemoryError:
        raise SceneFileError(f"{path} needs more memory than this machine has.",
                             "The file is damaged or too large.") from None
    except (zipfile.BadZipFile, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise SceneFileError(f"{path} is not a creator_nb scene file or is damaged "
                             f"({type(exc).__name__}: {exc}).", _HINT_OPEN) from None
    except Exception as exc:  # a value the scene model refuses, a missing key, ...
        raise SceneFileError(f"{path} is damaged: {type(exc).__name__}: {exc}.",
                             "Open another copy of the scene.") from None


# -- format 1 ---------------------------------------------------------------------
_V1_SCENE_TRAITS = ("canvas_width", "canvas_height", "tool", "pen_color", "pen_width", "clips", "fps")


def _load_v1(z: zipfile.ZipFile, reader: _Reader, doc: dict) -> Stored:
    """Format 1: arrays in one ``arrays.npz``, textures as ``texture<i>.png``."""
    info = reader._info("arrays.npz")
    reader._charge(info.file_size, "an array bundle")
    npz = zipfile.ZipFile(io.BytesIO(z.read(info)))

    def array(key):
        try:
            member = npz.getinfo(key + ".npy")
        except KeyError:
            raise SceneFileError(f"{reader.path} is damaged: it names array {key!r} but does not hold it.",
                                 "Open another copy of the scene.") from None
        with npz.open(member) as fh:
            return reader._npy(fh, member.file_size, key)

    Scene, Model = _scene_class("Scene"), _scene_class("Model")
    Stroke = value_codec("stroke")[0]
    s = doc["scene"]
    scene = Scene()
    with scene.hold_trait_notifications():
        for k in _V1_SCENE_TRAITS:
            if k in s:
                setattr(scene, k, s[k])
    scene.strokes = [Stroke(array(f"stroke{i}"), **d) for i, d in enumerate(doc["strokes"])]
    models = []
    for i, e in enumerate(doc["models"]):
        kw = {key: array(f"model{i}_{key}") for key in e["arrays"]}
        if "texture" in e:
            kw["texture"] = reader.image(e["texture"])
        models.append(Model(name=e["name"], meta=e["meta"], **kw))
    scene.models = models
    sel = s.get("selection", -1)
    scene.selection = sel if isinstance(sel, int) and -1 <= sel < len(models) else -1
    return scene
