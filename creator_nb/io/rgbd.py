"""Photos for placing models in a real place: an RGB photo, optionally a depth map, intrinsics, a pose.

A notebook has no live phone camera, so a photo stands in for the camera frame of CREATOR's and
MagicToon's AR views. :func:`load_photo` reads

* the colour photo (any format PIL reads, sniffed from the content, EXIF orientation applied),
  shrunk to at most ``max_side`` pixels (the intrinsics follow);
* an optional depth map: a 16-bit PNG in the dataset's units (``depth_scale`` raw values per
  metre: 5000 for TUM RGB-D, 1000 for ICL-NUIM / Kinect millimetres) or a float array in metres;
  it must have the photo's size;
* intrinsics from, in order: the ``intrinsics`` argument (an Open3D / JSON camera file, a dict,
  a 3x3 matrix, or the name of a known camera in :data:`KNOWN_CAMERAS`), the EXIF focal length
  (35 mm equivalent, or focal length with the focal-plane resolution), or a default field of
  view (:data:`DEFAULT_FOV_X`), in which case :attr:`ARPhoto.focal_source` says so;
* an optional camera-to-world pose (for "up" from gravity): a 4x4 matrix, or a trajectory in
  the Open3D ``.log`` format (:func:`read_trajectory_log`), written for the OpenCV camera frame.

Everything a user can get wrong raises :class:`~creator_nb.errors.PhotoARError`.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image, ImageOps

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.errors import ImageError, PhotoARError
from creator_nb.io.image import read_image_bytes, to_rgb8

__all__ = ["ARPhoto", "load_photo", "read_intrinsics", "read_depth", "read_trajectory_log",
           "exif_intrinsics", "KNOWN_CAMERAS", "DEPTH_SCALES", "DEFAULT_FOV_X", "MAX_SIDE"]

#: Horizontal field of view (degrees) assumed when a photo says nothing (a phone's main camera).
DEFAULT_FOV_X = 65.0
#: Longest side the photo is shrunk to (the AR view and the plane fit need no more).
MAX_SIDE = 1280

#: Published intrinsics at 640 x 480 (fx, fy, cx, cy): the PrimeSense/ROS default used by the
#: ICL-NUIM and Open3D samples, and the TUM RGB-D benchmark's calibrated Freiburg 1-3 cameras.
KNOWN_CAMERAS = {
    "primesense": (525.0, 525.0, 319.5, 239.5, 640, 480),
    "tum_fr1": (517.3, 516.5, 318.6, 255.3, 640, 480),
    "tum_fr2": (520.9, 521.0, 325.1, 249.7, 640, 480),
    "tum_fr3": (535.4, 539.2, 320.1, 247.6, 640, 480),
}
#: Raw 16-bit depth values per metre of the RGB-D datasets.
DEPTH_SCALES = {"tum": 5000.0, "icl": 1000.0, "kinect": 1000.0, "mm": 1000.0}


@dataclass
class ARPhoto:
    """A photo to place models in.

    Attributes
    ----------
    rgb : (H, W, 3) uint8
    K : (3, 3) float64
        Intrinsics in the pixels of ``rgb``.
    depth : (H, W) float64 or None
        Metres along the optical axis, 0 where missing.
    pose : (4, 4) float64 or None
        Camera-to-world pose in the OpenGL camera frame (world y up), if known.
    focal_source : str
        ``"intrinsics"``, ``"exif"`` or ``"default fov"``.
    name : str
    """

    rgb: np.ndarray
    K: np.ndarray
    depth: np.ndarray | None = None
    pose: np.ndarray | None = None
    focal_source: str = "intrinsics"
    name: str = ""
    notes: list = field(default_factory=list)

    @property
    def size(self):
        """``(width, height)`` in pixels."""
        return self.rgb.shape[1], self.rgb.shape[0]

    @property
    def up(self):
        """The world's up direction in the camera frame when the pose is known, else None."""
        if self.pose is None:
            return None
        return self.pose[:3, :3].T @ np.array([0.0, 1.0, 0.0])

    def points(self):
        """Camera-frame points of the depth map, ``(H, W, 3)`` (NaN where missing)."""
        if self.depth is None:
            raise PhotoARError(f"The photo {self.name!r} has no depth map.",
                               hint="Load one with depth=..., or find the plane from four clicks or a sheet of paper.")
        return cam.back_project(self.depth, self.K)


def _open(image, what):
    if isinstance(image, Image.Image):
        return image
    if isinstance(image, (bytes, bytearray, memoryview)):
        return read_image_bytes(image, name=what)
    if isinstance(image, (str, os.PathLike)):
        p = Path(image)
        if not p.is_file():
            raise PhotoARError(f"There is no file {str(p)!r} for the {what}.", hint="Check the path.")
        return read_image_bytes(p.read_bytes(), name=p.name)
    return None


def read_intrinsics(source, width=None, height=None) -> np.ndarray:
    """Intrinsics ``K (3, 3)`` from a camera description, scaled to ``width x height`` if given.

    Parameters
    ----------
    source : str, path, dict or (3, 3) array
        A name in :data:`KNOWN_CAMERAS`; a JSON file or dict either in Open3D's format
        (``width``, ``height``, ``intrinsic_matrix`` column-major) or ``{fx, fy, cx, cy[, width,
        height]}``; or a matrix.
    width, height : int, optional
        The photo's size; a description made for another size of the same aspect is rescaled.
    """
    native = None
    if isinstance(source, str) and source in KNOWN_CAMERAS:
        fx, fy, cx, cy, w, h = KNOWN_CAMERAS[source]
        K, native = cam.intrinsic_matrix(fx, fy, cx, cy), (w, h)
    elif isinstance(source, (str, os.PathLike, dict)):
        if isinstance(source, dict):
            d = source
        else:
            p = Path(source)
            if not p.is_file():
                raise PhotoARError(f"{str(source)!r} is neither a known camera ({', '.join(KNOWN_CAMERAS)}) nor a file.",
                                   hint="Give a camera JSON file or one of the known camera names.")
            try:
                d = json.loads(p.read_text())
            except (ValueError, UnicodeDecodeError) as exc:
                raise PhotoARError(f"The camera file {p.name!r} is not JSON ({exc}).",
                                   hint="Write {\"fx\": ..., \"fy\": ..., \"cx\": ..., \"cy\": ...}.") from None
        try:
            if "intrinsic_matrix" in d:
                K = np.asarray(d["intrinsic_matrix"], dtype=float).reshape(3, 3).T  # column-major
            else:
                K = cam.intrinsic_matrix(d["fx"], d["fy"], d["cx"], d["cy"])
        except (KeyError, ValueError, TypeError) as exc:
            raise PhotoARError(f"The camera description lacks or garbles {exc}.",
                               hint="Give fx, fy, cx, cy (pixels), or Open3D's intrinsic_matrix.") from None
        if "width" in d and "height" in d:
            native = (int(d["width"]), int(d["height"]))
        K = cam.check_intrinsics(K)
    else:
        K = cam.check_intrinsics(source)
    if native is not None and width is not None and (width, height) != native:
        sx, sy = width / native[0], height / native[1]
        if abs(sx - sy) > 0.01 * sx:
            raise PhotoARError(
                f"The intrinsics are for a {native[0]}x{native[1]} image but the photo is {width}x{height} "
                "(another aspect ratio).", hint="Use the intrinsics of the camera that took this photo.")
        K = _scale_K(K, sx, sy)
    return K


def _scale_K(K, sx, sy):
    K = K.copy()
    # pixel centres: u' + 0.5 = s (u + 0.5)
    K[0, 0] *= sx
    K[1, 1] *= sy
    K[0, 2] = sx * (K[0, 2] + 0.5) - 0.5
    K[1, 2] = sy * (K[1, 2] + 0.5) - 0.5
    return K


def exif_intrinsics(im: Image.Image, width, height):
    """Intrinsics from a PIL image's EXIF focal length for its upright ``width x height``, or None."""
    try:
        exif = im.getexif()
        sub = exif.get_ifd(0x8769)
    except Exception:  # broken EXIF is common and not the user's fault
        return None
    f35 = sub.get(41989) or exif.get(41989)
    if f35:
        f = float(f35) * np.hypot(width, height) / np.hypot(36.0, 24.0)
        return cam.intrinsic_matrix(f, f, (width - 1) / 2, (height - 1) / 2)
    fmm, xres, unit = sub.get(37386), sub.get(41486), sub.get(41488, 2)
    if fmm and xres:
        per_mm = float(xres) / {2: 25.4, 3: 10.0, 4: 1.0}.get(int(unit), 25.4)
        # the resolution refers to the sensor's native (unrotated) width
        native_w = sub.get(40962) or width
        f = float(fmm) * per_mm * max(width, height) / max(float(native_w), 1.0)
        return cam.intrinsic_matrix(f, f, (width - 1) / 2, (height - 1) / 2)
    return None


def read_depth(depth, depth_scale=1000.0) -> np.ndarray:
    """A depth map in metres ``(H, W)`` float64 (0 where missing).

    ``depth`` is a path / bytes of a 16-bit (or 32-bit integer) PNG holding ``depth_scale``
    raw values per metre, or an array: integer arrays are divided by ``depth_scale``, float
    arrays are taken as metres. A string ``depth_scale`` names one of :data:`DEPTH_SCALES`.
    """
    if isinstance(depth_scale, str):
        if depth_scale not in DEPTH_SCALES:
            raise PhotoARError(f"Unknown depth scale {depth_scale!r}.", hint=f"Use a number or one of {sorted(DEPTH_SCALES)}.")
        depth_scale = DEPTH_SCALES[depth_scale]
    if not depth_scale or depth_scale <= 0:
        raise PhotoARError(f"The depth scale must be positive, not {depth_scale}.",
                           hint="Give raw values per metre (TUM: 5000, millimetres: 1000).")
    im = _open(depth, "depth map")
    if im is not None:
        if im.mode not in ("I;16", "I;16B", "I;16L", "I", "F"):
            raise PhotoARError(f"The depth map is an {im.mode} image, not 16-bit depth.",
                               hint="Use the 16-bit PNG the depth camera wrote (a coloured depth picture cannot be measured).")
        arr = np.array(im)
    else:
        arr = np.asarray(depth)
    if arr.ndim != 2 or arr.size == 0:
        raise PhotoARError(f"A depth map has one value per pixel, not shape {arr.shape}.", hint="Pass an (H, W) array.")
    if np.issubdtype(arr.dtype, np.integer):
        d = arr.astype(np.float64) / float(depth_scale)
    elif np.issubdtype(arr.dtype, np.floating):
        d = arr.astype(np.float64)
    else:
        raise PhotoARError(f"A depth map of {arr.dtype} values cannot be read.", hint="Use integers or metres.")
    d[~np.isfinite(d) | (d < 0)] = 0.0
    if not np.any(d > 0):
        raise PhotoARError("The depth map is empty (no pixel has a depth).", hint="Check the file and the depth scale.")
    return d


def read_trajectory_log(path) -> list:
    """Camera-to-world poses of an Open3D / ICL-NUIM ``.log`` trajectory, as written: a list of
    ``(4, 4)`` arrays for the OpenCV camera frame (pass one to :func:`load_photo` as ``pose``)."""
    rows = [ln.split() for ln in Path(path).read_text().splitlines() if ln.strip()]
    if len(rows) % 5:
        raise PhotoARError(f"{Path(path).name!r} is not a trajectory log (5 lines per pose).",
                           hint="Each pose is a line of three ids and four lines of a 4x4 matrix.")
    poses = []
    try:
        for i in range(0, len(rows), 5):
            poses.append(np.array(rows[i + 1:i + 5], dtype=float).reshape(4, 4))
    except ValueError:
        raise PhotoARError(f"Pose {i // 5} of {Path(path).name!r} is not a 4x4 matrix of numbers.",
                           hint="Check the file.") from None
    return poses


def load_photo(image, depth=None, intrinsics=None, *, depth_scale=1000.0, pose=None,
               fov_x=DEFAULT_FOV_X, max_side=MAX_SIDE, name=None) -> ARPhoto:
    """Read a photo, optionally with depth, intrinsics and pose (see the module docstring).

    Parameters
    ----------
    image : path, bytes, PIL image or (H, W, 3) array
    depth : path, bytes or (H, W) array, optional
        Must have the photo's size (before shrinking).
    intrinsics : see :func:`read_intrinsics`, optional
    depth_scale : float or str
        Raw depth values per metre (TUM 5000, ICL-NUIM 1000) or a name in :data:`DEPTH_SCALES`.
    pose : (4, 4) array_like, optional
        Camera-to-world pose in the OpenCV frame (as RGB-D trajectories write it).
    fov_x : float
        Horizontal field of view assumed when neither intrinsics nor EXIF give one.
    max_side : int
        Longer side after shrinking.
    """
    im = _open(image, "photo")
    name = name or (Path(image).name if isinstance(image, (str, os.PathLike)) else "photo")
    notes = []
    if im is not None:
        try:
            if depth is None and intrinsics is None and max(im.size) > 2 * max_side:
                # decode a large JPEG at 1/2, 1/4 or 1/8 scale (EXIF focal lengths scale with it)
                s0 = max_side / max(im.size)
                im.draft("RGB", (int(np.ceil(im.size[0] * s0)), int(np.ceil(im.size[1] * s0))))
            up = ImageOps.exif_transpose(im)
            up.load()
        except Exception as exc:
            raise ImageError(f"The photo {name!r} could not be decoded ({exc}).", hint="Export it again as PNG or JPEG.") from None
        w0, h0 = up.size
        K_exif = exif_intrinsics(im, w0, h0)
        rgb = to_rgb8(np.asarray(up.convert("RGBA") if up.mode in ("P", "LA", "PA") else up))
    else:
        rgb = to_rgb8(np.asarray(image))
        h0, w0 = rgb.shape[:2]
        K_exif = None
    if intrinsics is not None:
        K, source = read_intrinsics(intrinsics, w0, h0), "intrinsics"
    elif K_exif is not None:
        K, source = K_exif, "exif"
    else:
        K, source = cam.intrinsics_from_fov(w0, h0, fov_x), "default fov"
        notes.append(f"no focal length known: assumed a {fov_x:g} degree horizontal field of view")
    D = None
    if depth is not None:
        D = read_depth(depth, depth_scale)
        if D.shape != (h0, w0):
            raise PhotoARError(
                f"The depth map is {D.shape[1]}x{D.shape[0]} but the photo is {w0}x{h0}.",
                hint="Use the depth map registered to this photo (same size), or resize both the same way.")
    T = None
    if pose is not None:
        T = cam.opencv_to_gl_pose(pose)
        R = T[:3, :3]
        if not np.allclose(R.T @ R, np.eye(3), atol=1e-4) or np.linalg.det(R) < 0:
            raise PhotoARError("The camera pose's rotation is not a rotation.", hint="Pass a rigid camera-to-world 4x4 matrix.")
    s = min(1.0, max_side / max(w0, h0))
    if s < 1.0:
        w1, h1 = max(1, round(w0 * s)), max(1, round(h0 * s))
        rgb = np.asarray(Image.fromarray(rgb).resize((w1, h1), Image.LANCZOS))
        K = _scale_K(K, w1 / w0, h1 / h0)
        if D is not None:  # nearest: never average depths across an object's edge
            D = np.asarray(Image.fromarray(D.astype(np.float32)).resize((w1, h1), Image.NEAREST), dtype=np.float64)
    return ARPhoto(rgb=np.ascontiguousarray(rgb), K=K, depth=D, pose=T, focal_source=source, name=name, notes=notes)
