"""Models placed in a photo: the photo's plane and camera, and instances of models standing on it.

CREATOR places its models on an ARCore plane; MagicToon registers them on the drawing card and
copies them with a double tap on the virtual grid plane ("a forest can be created by making a
few copies of a tree model", Sec. 4.3, Fig. 6c). Here a photo stands in for the camera frame:

* :class:`ARPlane` holds the photo (and its depth), the intrinsics and the camera pose in the
  **plane's world frame**: the plane is ``y = 0`` with its normal ``+y``, metres, x along the
  camera's right, so models stand on it the way they stand in the 3-D view (y up).
* :class:`Placement` is one instance of a model of the scene (an index into ``scene.models``):
  position on the plane, rotation about the normal, scale. Copies are placements of the same
  model, never duplicated meshes; the model's lowest point sits on the plane, the centre of its
  footprint at ``position``.
* :class:`ARScene` is what the scene stores (``scene.ar``): the plane and the placements, with
  the operations of the AR view (place by a click ray, copy, move, rotate, scale), each checked
  first so a rejected one leaves everything as it was.

Every mistake a user can make (a click above the horizon or off the plane, a model behind the
camera, a missing model) raises :class:`~creator_nb.errors.PhotoARError`.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import traitlets
from traitlets import Bool, Dict, Float, Instance, Int, List, Unicode

from creator_nb.algorithms.camera import pinhole as cam
from creator_nb.algorithms.camera.plane import PlaneFit
from creator_nb.errors import PhotoARError
from creator_nb.model.stored import Stored
from creator_nb.model.traits import Array

__all__ = ["ARPlane", "Placement", "ARScene", "PlaneHits", "model_base", "reading_height", "GRID_MARGIN",
           "PLANE_DEPTH_TOLERANCE", "READING_FRACTION", "LOOK_DOWN_COS", "LYING",
           "UPRIGHT_MIN_LEVEL"]

#: A plane found from clicks or a sheet extends this many times its rectangle (MagicToon's
#: virtual grid plane is larger than the card); a depth plane extends 50% beyond its inliers
#: (the floor goes on under the furniture).
GRID_MARGIN = {"clicks": 3.0, "sheet": 3.0, "depth": 1.5}
#: Nearest distance (metres) of a placed model's base to the camera's plane.
NEAR = 0.02
#: A depth pixel within this fraction of the distance to the plane along its ray lies on the plane;
#: nearer than that, a real object stands in front of the plane (hides it, its grid and shadows).
PLANE_DEPTH_TOLERANCE = 0.03
#: A newly placed model spans about this fraction of the photo's height (seen at the middle of the
#: plane's rectangle), so it reads in the photo whatever the camera's distance.
READING_FRACTION = 1 / 3
#: A camera whose optical axis is within ~30 degrees of straight down (the cosine of that angle)
#: looks down on the plane: a model standing upright would show it only its top (a flat disc of
#: the mirrored back texture), so new models lie on the plane, front up, head towards the top of
#: the photo, as a drawing lies on its sheet of paper (MagicToon's image target).
LOOK_DOWN_COS = float(np.cos(np.radians(30)))
#: The tilt of a model lying on its back on the plane (radians about its x axis).
LYING = -np.pi / 2
#: The level part of the camera's backward axis must be at least this long (the camera at most
#: ~78 degrees from level) for clicks on an upright plane facing it to give heights
#: (:meth:`ARPlane.hit_upright`).
UPRIGHT_MIN_LEVEL = 0.2


def reading_height(K, image_height, camera_pose, point) -> float:
    """World height (metres) of a model that spans :data:`READING_FRACTION` of a photo's height at
    world ``point (3,)`` (on the plane), for intrinsics ``K (3, 3)`` and the camera-to-world pose
    ``camera_pose (4, 4)``: ``fraction * H * depth / fy``."""
    T = np.asarray(camera_pose, float)
    depth = float(-(np.linalg.inv(T) @ np.append(np.asarray(point, float), 1.0))[2])
    if not np.isfinite(depth) or depth <= 0:
        depth = float(T[1, 3])
    return READING_FRACTION * float(image_height) * depth / float(np.asarray(K)[1, 1])


class PlaneHits(NamedTuple):
    """Where every pixel's ray meets the plane (:meth:`ARPlane.pixel_hits`).

    Attributes
    ----------
    X : (H, W, 3) float64
        World points on the plane (NaN above the horizon).
    t : (H, W) float64
        Their depths along the optical axis (NaN above the horizon).
    on_plane : (H, W) bool
        The depth map sees the plane there (within :data:`PLANE_DEPTH_TOLERANCE`); all False
        without a depth map.
    in_front : (H, W) bool
        The depth map sees a real object in front of the plane there; all False without one.
    """

    X: np.ndarray
    t: np.ndarray
    on_plane: np.ndarray
    in_front: np.ndarray


def _tilt_matrix(tilt) -> np.ndarray:
    c, s = np.cos(tilt), np.sin(tilt)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def model_base(V, tilt=0.0) -> np.ndarray:
    """The point of a model that stands on the plane: footprint centre (x, z of the bounding
    box's centre) at the lowest y, once the model is tilted by ``tilt`` radians about its x axis
    (:attr:`Placement.tilt`; for a model lying on its back, the centre of its back). ``V (n, 3)``
    -> ``(3,)`` in the model's own frame."""
    V = np.asarray(V, dtype=np.float64)
    if V.ndim != 2 or V.shape[1] != 3 or len(V) == 0:
        raise PhotoARError("The model has no vertices to stand on the plane.", hint="Make or load a model first.")
    R = _tilt_matrix(tilt)
    U = V @ R.T if tilt else V
    lo, hi = U.min(axis=0), U.max(axis=0)
    b = np.array([(lo[0] + hi[0]) / 2, lo[1], (lo[2] + hi[2]) / 2])
    return R.T @ b if tilt else b


class ARPlane(Stored):
    """A photo, its camera and the plane models stand on (world frame = the plane's frame)."""

    photo = Array(dtype=np.uint8, shape=(None, None, 4), help="The photo, (H, W, 4) uint8 RGBA, top row first.").tag(stored="png")
    depth = Array(dtype=np.float32, shape=(None, None), help="Metres along the optical axis (H, W), 0 where missing; or None.").tag(stored=True)
    K = Array(dtype=np.float64, shape=(3, 3), help="Intrinsics in the photo's pixels.").tag(stored=True)
    camera_pose = Array(dtype=np.float64, shape=(4, 4), help="Camera-to-world (OpenGL camera frame; world: plane y = 0, metres).").tag(stored=True)
    corners = Array(dtype=np.float64, shape=(4, 3), help="The supporting rectangle on the plane (world), counter-clockwise from above.").tag(stored=True)
    grid = Array(dtype=np.float64, shape=(4, 3), help="The extent of the grid plane shown and usable for placing (world).").tag(stored=True)
    source = Unicode("depth", help="How the plane was found: 'depth', 'clicks' or 'sheet'.").tag(stored=True)
    model_height = Float(0.3, help="Height in metres a newly placed model gets.").tag(stored=True)
    info = Dict(help="JSON-able diagnostics of the plane fit.").tag(stored=True)
    name = Unicode("", help="The photo's name (its file name when it was read from one).").tag(stored=True)
    focal_source = Unicode("intrinsics", help="Where the focal length came from: 'intrinsics', 'exif' or "
                                              "'default fov'.").tag(stored=True)
    fill_holes = Bool(True, help="Fill the depth map's enclosed holes from their neighbourhood before it hides "
                                 "models (creator_nb.algorithms.camera.holes); False: the depth as measured.").tag(stored=True)

    @traitlets.validate("camera_pose")
    def _valid_pose(self, proposal):
        T = proposal["value"]
        R = T[:3, :3]
        if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0 or not np.allclose(T[3], [0, 0, 0, 1]):
            raise PhotoARError("The camera pose is not a rigid transform.", hint="Pass a 4x4 rotation + translation.")
        if T[1, 3] <= 0:
            raise PhotoARError("The camera is below the plane it looks at.", hint="Check the plane's normal.")
        return T

    @traitlets.validate("depth")
    def _valid_depth(self, proposal):
        d = proposal["value"]
        if d is not None and self.photo is not None and d.shape != self.photo.shape[:2]:
            raise PhotoARError(f"The depth map is {d.shape[1]}x{d.shape[0]} but the photo is "
                               f"{self.photo.shape[1]}x{self.photo.shape[0]}.", hint="Use the depth map registered to this photo.")
        return d

    # -- construction -------------------------------------------------------
    @classmethod
    def from_fit(cls, photo, fit: PlaneFit) -> "ARPlane":
        """The plane of ``fit`` (camera frame) for ``photo`` (an :class:`~creator_nb.io.rgbd.ARPhoto`)."""
        F = fit.frame()  # plane-to-camera
        cam_pose = np.linalg.inv(F)  # camera-to-plane: the camera's pose in the plane's world
        world = lambda X: (np.column_stack([X, np.ones(len(X))]) @ cam_pose.T)[:, :3]  # noqa: E731
        corners = world(fit.corners)
        corners[:, 1] = 0.0
        c = corners.mean(axis=0)
        grid = c + GRID_MARGIN.get(fit.source, 1.0) * (corners - c)
        rgba = np.dstack([photo.rgb, np.full(photo.rgb.shape[:2], 255, np.uint8)])
        height = reading_height(photo.K, photo.rgb.shape[0], cam_pose, corners.mean(axis=0))
        if cam_pose[1, 2] <= LOOK_DOWN_COS:   # a standing model: never up to the camera
            height = min(height, 0.5 * float(fit.offset))
        info = {k: (float(v) if isinstance(v, (np.floating, float)) else int(v) if isinstance(v, (np.integer, int)) else v)
                for k, v in fit.info.items() if isinstance(v, (str, int, float, np.floating, np.integer))}
        return cls(photo=rgba, depth=None if photo.depth is None else photo.depth.astype(np.float32), K=photo.K,
                   camera_pose=cam_pose, corners=corners, grid=grid, source=fit.source,
                   model_height=height, info=info, name=str(getattr(photo, "name", "") or ""),
                   focal_source=str(getattr(photo, "focal_source", "intrinsics") or "intrinsics"))

    # -- geometry -------------------------------------------------------------
    @property
    def occluder_depth(self):
        """``(H, W)`` float64 metres the occluders are made of: the depth map with its enclosed holes
        filled (:func:`creator_nb.algorithms.camera.holes.fill_depth_holes`) unless :attr:`fill_holes`
        is off; None without a depth map. Cached per depth map."""
        if self.depth is None:
            return None
        cached = getattr(self, "_filled", None)
        if cached is not None and cached[0] is self.depth and cached[1] == self.fill_holes:
            return cached[2]
        depth = np.asarray(self.depth, np.float64)
        if self.fill_holes:
            from creator_nb.algorithms.camera.holes import fill_depth_holes
            depth = fill_depth_holes(depth)[0]
        self._filled = (self.depth, self.fill_holes, depth)
        return depth

    @property
    def size(self):
        """``(width, height)`` of the photo in pixels."""
        return self.photo.shape[1], self.photo.shape[0]

    @property
    def world_to_camera(self) -> np.ndarray:
        return np.linalg.inv(self.camera_pose)

    def to_camera(self, Xw) -> np.ndarray:
        """World points ``(n, 3)`` in the camera frame."""
        Xw = np.asarray(Xw, float).reshape(-1, 3)
        T = self.world_to_camera
        return Xw @ T[:3, :3].T + T[:3, 3]

    def project(self, Xw):
        """Pixels ``(n, 2)`` and depths ``(n,)`` of world points (NaN pixels behind the camera)."""
        return cam.project(self.to_camera(Xw), self.K)

    def ray(self, uv):
        """World origin ``(3,)`` and unit direction ``(3,)`` of the ray through pixel ``uv``."""
        d = cam.pixel_ray(np.asarray(uv, float), self.K)
        return self.camera_pose[:3, 3].copy(), self.camera_pose[:3, :3] @ d

    def hit_at_height(self, uv, height, *, on_grid=True) -> np.ndarray:
        """The point ``height`` metres above the plane seen at pixel ``uv``: where its ray meets the
        level plane ``y = height`` (a motion path in the air, CREATOR's recorded trajectory). With
        ``on_grid``, the point below it must be on the grid.

        Raises
        ------
        PhotoARError
            As :meth:`hit`, or the height is not below the camera, or the ray never gets that low.
        """
        h = float(height)
        if not np.isfinite(h) or h < 0:
            raise PhotoARError(f"A path point's height must be 0 or more metres, not {height}.", hint="Set the height >= 0.")
        if h == 0:
            return self.hit(uv, on_grid=on_grid)
        cam_h = float(self.camera_pose[1, 3])
        if h >= cam_h:
            raise PhotoARError(f"{h:.2f} m is not below the camera ({cam_h:.2f} m above the plane).",
                               hint="Lower the path's height.")
        self.hit(uv, on_grid=False)      # the same checks of the pixel (inside the photo, below the horizon)
        o, d = self.ray(uv)
        X = o - ((o[1] - h) / d[1]) * d
        X[1] = h
        if on_grid and not self.on_grid(X):
            raise PhotoARError("The point under that one is off the plane (outside the detected floor/table).",
                               hint="Click inside the grid, or lower the height.", where=np.asarray(uv, float))
        return X

    def upright_normal(self) -> np.ndarray:
        """``(3,)`` unit normal of the upright (vertical) planes that face the camera: the level part
        of the camera's backward axis.

        Raises
        ------
        PhotoARError
            The camera looks nearly straight down (:data:`UPRIGHT_MIN_LEVEL`): an upright plane is
            seen edge on, so clicks on it cannot say a height.
        """
        back = np.asarray(self.camera_pose, float)[:3, 2].copy()
        back[1] = 0.0
        n = float(np.linalg.norm(back))
        if n < UPRIGHT_MIN_LEVEL:
            raise PhotoARError("The photo looks down on the plane: a path in the air cannot be drawn on it by clicks.",
                               hint="Use the Height slider with Draw walk path instead, or load a path file.")
        return back / n

    def hit_upright(self, uv, through) -> np.ndarray:
        """Where the ray through pixel ``uv`` meets the upright plane through world point ``through
        (3,)`` that faces the camera (:meth:`upright_normal`): a point of a motion path drawn in the
        air in front of a placed model (CREATOR draws it by moving the phone in space). Its ``y``
        is its height above the plane, negative below it.

        Raises
        ------
        PhotoARError
            The pixel is outside the photo, the camera looks straight down, or the point would be
            behind the camera.
        """
        uv = np.asarray(uv, float).reshape(2)
        w, h = self.size
        if not (np.all(np.isfinite(uv)) and -0.5 <= uv[0] <= w - 0.5 and -0.5 <= uv[1] <= h - 0.5):
            raise PhotoARError(f"The click ({uv[0]:.0f}, {uv[1]:.0f}) is outside the {w}x{h} photo.",
                               hint="Click in the photo.", where=uv if np.all(np.isfinite(uv)) else None)
        n = self.upright_normal()
        o, d = self.ray(uv)
        den = float(d @ n)
        t = float((np.asarray(through, float) - o) @ n) / den if abs(den) > 1e-12 else -1.0
        if not t > 0:
            raise PhotoARError("That point would be behind the camera.", hint="Click nearer the model.", where=uv)
        return o + t * d

    def hit(self, uv, *, on_grid=True) -> np.ndarray:
        """Where the ray through pixel ``uv`` meets the plane (world, ``y = 0``).

        Raises
        ------
        PhotoARError
            The pixel is outside the photo, above the plane's horizon, or (with ``on_grid``) the
            point is off the grid plane.
        """
        uv = np.asarray(uv, float).reshape(2)
        w, h = self.size
        if not (np.all(np.isfinite(uv)) and -0.5 <= uv[0] <= w - 0.5 and -0.5 <= uv[1] <= h - 0.5):
            raise PhotoARError(f"The click ({uv[0]:.0f}, {uv[1]:.0f}) is outside the {w}x{h} photo.",
                               hint="Click on the plane in the photo.", where=uv if np.all(np.isfinite(uv)) else None)
        o, d = self.ray(uv)
        if d[1] > -1e-9:
            raise PhotoARError("That point is above the horizon: its ray never meets the plane.",
                               hint="Click on the floor or table (the grid).", where=uv)
        X = o - (o[1] / d[1]) * d
        X[1] = 0.0
        if on_grid and not self.on_grid(X):
            raise PhotoARError("That point is off the plane (outside the detected floor/table).",
                               hint="Click inside the grid.", where=uv)
        return X

    def pixel_hits(self) -> PlaneHits:
        """Where the ray of every pixel meets the plane, and what the depth map sees there.

        The one place the photo's pixels are intersected with the plane: the AR view's occluder
        (which leaves the plane's own pixels out), the composited pictures' grid and shadows
        (hidden where a real object stands in front) and the exports all use it.
        """
        w, h = self.size
        R = cam.pixel_rays(self.K, w, h)  # z = -1: t is the depth along the optical axis
        T = self.camera_pose
        d = R @ T[:3, :3].T
        o = T[:3, 3]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -o[1] / d[..., 1]
        t[~(t > 0)] = np.nan
        X = o + t[..., None] * d
        if self.depth is None:
            none = np.zeros((h, w), bool)
            return PlaneHits(X, t, none, none.copy())
        depth = self.occluder_depth
        seen = np.isfinite(depth) & (depth > 0) & np.isfinite(t)
        with np.errstate(invalid="ignore"):
            on = seen & (np.abs(depth - t) <= PLANE_DEPTH_TOLERANCE * t)
            front = seen & (depth < (1.0 - PLANE_DEPTH_TOLERANCE) * t)
        return PlaneHits(X, t, on, front)

    def on_grid(self, X) -> bool:
        """Whether world point ``X`` (on the plane) lies inside the grid rectangle."""
        g = self.grid[:, [0, 2]]
        p = np.asarray(X, float)[[0, 2]]
        e = np.roll(g, -1, axis=0) - g
        r = p - g
        cross = e[:, 0] * r[:, 1] - e[:, 1] * r[:, 0]
        return bool(np.all(cross >= -1e-9) or np.all(cross <= 1e-9))


class Placement(Stored):
    """One instance of a scene model standing on the plane.

    The model-to-world matrix is ``T(position) R_y(yaw) R_x(tilt) S(scale) T(-base)`` with ``base``
    the model's :func:`model_base` (for its tilt): its lowest point on the plane, footprint centred
    at ``position``. A model stands upright (``tilt = 0``) facing the camera, or, in a photo taken
    looking down on the plane, lies on its back (``tilt =`` :data:`LYING`) with its front up, as a
    drawing lies on its sheet (:meth:`ARScene.facing`).
    """

    model = Int(0, help="Index into scene.models of the model this is an instance of.").tag(stored=True)
    position = Array(dtype=np.float64, shape=(3,), default_value=np.zeros(3),
                     help="Where the model's base stands, world metres (y = 0: on the plane).").tag(stored=True)
    yaw = Float(0.0, help="Rotation about the plane's normal, radians (counter-clockwise from above).").tag(stored=True)
    tilt = Float(0.0, help="Rotation about the model's own x axis before the yaw, radians: 0 stands upright, "
                           "-pi/2 lies on its back, front up (a camera looking down on the plane).").tag(stored=True)
    scale = Float(1.0, help="World metres per model unit.").tag(stored=True)
    base = Array(dtype=np.float64, shape=(3,), allow_none=True,
                 help="The model point standing at position (model units); None: the model's own "
                      "lowest point (model_base). Pieces of one drawing share their group's base.").tag(stored=True)
    group = Int(-1, help="Placements of one group (the pieces of one character of a drawing) share this number "
                         "(>= 0) and move, turn, scale, walk and go together; -1: on its own.").tag(stored=True)
    clip = Unicode(None, allow_none=True,
                   help="The name of the scene clip this instance plays (one of scene.clips animating its model; "
                        "MagicToon's copies, each animated on its own); None: the scene's playing clip, as the "
                        "3-D view; '': none, it stands still.").tag(stored=True)
    walk_path = List(help="The drawn path (photo pixels [u, v] or [u, v, height]) its walk was made from, so "
                          "a change of the smoothing remakes it; empty for a recorded one.").tag(stored=True)
    lift = Float(0.0, help="Metres above the plane (a motion path in the air carries it there); 0 stands on it."
                 ).tag(stored=True)
    walk = Instance("creator_nb.model.clip.Clip", allow_none=True,
                    help="The motion path this instance walks (a creator_nb.model.clip.Clip of whole-model keys "
                         "in the plane's world frame, CREATOR's motion path), or None. It belongs to the "
                         "placement, not to scene.clips: it moves this instance in the photo only.").tag(stored=True)

    @traitlets.validate("scale")
    def _valid_scale(self, proposal):
        s = proposal["value"]
        if not (np.isfinite(s) and s > 0):
            raise PhotoARError(f"A scale must be a positive number, not {s}.", hint="Scale by a factor > 0.")
        return s

    @traitlets.validate("position")
    def _valid_position(self, proposal):
        p = proposal["value"]
        if abs(p[1]) > 1e-6:
            raise PhotoARError(f"A placed model stands on the plane (y = 0), not at height {p[1]:.3g}.",
                               hint="Place it by clicking on the plane.")
        return p

    @traitlets.validate("lift")
    def _valid_lift(self, proposal):
        h = proposal["value"]
        if not (np.isfinite(h) and h >= 0):
            raise PhotoARError(f"A placed model is on or above the plane, not {h} m.", hint="Give a height >= 0.")
        return h

    @traitlets.validate("walk")
    def _valid_walk(self, proposal):
        clip = proposal["value"]
        if clip is not None and len(clip.model_times) < 2:
            raise PhotoARError(f"The walk {clip.name!r} has no path: it needs two or more whole-model keys.",
                               hint="Draw a path of two or more clicks on the plane and press Walk.")
        return clip

    @traitlets.validate("model")
    def _valid_model(self, proposal):
        if proposal["value"] < 0:
            raise PhotoARError("A placement refers to a model by its index in the scene (>= 0).", hint="")
        return proposal["value"]

    def rotation(self) -> np.ndarray:
        """``(3, 3)``: ``R_y(yaw) R_x(tilt)``."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        Ry = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        return Ry @ _tilt_matrix(self.tilt)

    def base_point(self, V) -> np.ndarray:
        """``(3,)`` model point standing at :attr:`position`: :attr:`base`, else :func:`model_base`."""
        return model_base(V, self.tilt) if self.base is None else np.asarray(self.base, float)

    def matrix(self, V) -> np.ndarray:
        """Model-to-world ``(4, 4)`` for the model's rest vertices ``V (n, 3)``."""
        M = np.eye(4)
        M[:3, :3] = self.rotation() * self.scale
        M[:3, 3] = self.position - M[:3, :3] @ self.base_point(V)
        M[1, 3] += self.lift
        return M

    def world_vertices(self, V) -> np.ndarray:
        """The model's vertices ``(n, 3)`` in the world."""
        M = self.matrix(V)
        return np.asarray(V, float) @ M[:3, :3].T + M[:3, 3]

    def quaternion(self) -> np.ndarray:
        """Rotation (:meth:`rotation`) as ``(x, y, z, w)``."""
        qy = np.array([0.0, np.sin(self.yaw / 2), 0.0, np.cos(self.yaw / 2)])
        if not self.tilt:
            return qy
        return _qmul(qy, np.array([np.sin(self.tilt / 2), 0.0, 0.0, np.cos(self.tilt / 2)]))


def _qmul(a, b) -> np.ndarray:
    """Hamilton product of quaternions ``(x, y, z, w)``: rotation ``b`` then ``a``."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz])


class ARScene(Stored):
    """The photo's plane and the models placed on it (``scene.ar``)."""

    plane = Instance(ARPlane, allow_none=True, help="The photo, camera and plane.").tag(stored=True)
    placements = List(Instance(Placement), help="Instances of scene models on the plane.").tag(stored=True)
    selected = Int(-1, help="Index of the selected placement, -1 for none.").tag(stored=True)
    path = List(help="The motion path being drawn: clicked photo pixels [u, v], or [u, v, height] for a point "
                     "height metres above the plane (in the air), in order (Walk makes the selected "
                     "placement's walk of it).").tag(stored=True)
    path_smoothing = Int(3, help="Mid-point (Chaikin) smoothing passes a drawn or loaded motion path gets "
                                 "(CREATOR's motion path), 0 to 8.").tag(stored=True)
    walking = Bool(False, help="True while the walks play (every view of the photo shows it; not stored: "
                               "a scene opens with its models standing).")

    @traitlets.validate("path_smoothing")
    def _valid_smoothing(self, proposal):
        k = proposal["value"]
        if not 0 <= k <= 8:
            raise PhotoARError(f"Smoothing takes 0 to 8 passes, not {k}.", hint="Choose 0 to 8.")
        return k

    @property
    def walks(self) -> dict:
        """``{placement index: Clip}`` of the placements that walk a path."""
        return {i: p.walk for i, p in enumerate(self.placements) if p.walk is not None}

    def set_walk(self, index, clip) -> Placement:
        """Make ``clip`` (None: no walk) the walk of placement ``index``."""
        if not 0 <= index < len(self.placements):
            raise PhotoARError(f"There is no placed model {index} to walk.", hint="Select a placed model first.")
        for j in self.members(index):    # a character's pieces walk together
            self.placements[j].walk = clip
        return self.placements[index]

    def members(self, index) -> list:
        """Indices of the placements that go with placement ``index``: its group's (in order), or
        itself alone (``group`` -1)."""
        g = self.placements[index].group
        return [index] if g < 0 else [j for j, q in enumerate(self.placements) if q.group == g]

    def new_group(self) -> int:
        """A group number no placement has yet."""
        return 1 + max([q.group for q in self.placements], default=-1)

    def clear_walks(self) -> None:
        """No placement walks any more (and none plays)."""
        self.walking = False
        for p in self.placements:
            p.walk = None

    def require_plane(self) -> ARPlane:
        """The photo's plane; a :class:`~creator_nb.errors.PhotoARError` when there is none yet."""
        if self.plane is None:
            raise PhotoARError("There is no photo with a plane yet.",
                               hint="Load a photo and find its plane (depth, four clicks or a sheet of paper).")
        return self.plane


    def _check(self, p: Placement, V):
        """Refuse a placement whose model would be behind the camera or off the plane."""
        plane = self.require_plane()
        if not plane.on_grid(p.position):
            raise PhotoARError("The model would stand off the plane.", hint="Place it inside the grid.")
        Xc = plane.to_camera(p.world_vertices(V))
        if np.all(-Xc[:, 2] < NEAR) or -plane.to_camera(p.position)[0, 2] < NEAR:
            raise PhotoARError("The model would be behind the camera (or touch it).",
                               hint="Place it in front of the camera, on the grid, or make it smaller.")

    def facing(self, position) -> tuple:
        """``(yaw, tilt)`` of a new model at world ``position`` (on the plane), so that the camera
        sees its front: upright, turned towards the camera; when the camera looks down on the
        plane (:data:`LOOK_DOWN_COS`), lying on its back, head towards the top of the photo."""
        T = self.require_plane().camera_pose
        if T[1, 2] > LOOK_DOWN_COS:
            up = T[:3, 1]                  # the photo's up, on the plane
            return float(np.arctan2(-up[0], -up[2])), LYING
        d = T[:3, 3] - np.asarray(position, float)
        if np.hypot(d[0], d[2]) < 1e-9:
            return 0.0, 0.0
        return float(np.arctan2(d[0], d[2])), 0.0

    def default_scale(self, V) -> float:
        """Scale giving a model of vertices ``V`` the plane's :attr:`ARPlane.model_height`."""
        h = float(np.ptp(np.asarray(V)[:, 1]))
        return self.require_plane().model_height / (h if h > 0 else 1.0)

    def add(self, model_index, V, position, *, yaw=None, tilt=None, scale=None, select=True) -> Placement:
        """Place a new instance of model ``model_index`` (rest vertices ``V``) at ``position``;
        ``yaw`` and ``tilt`` default to :meth:`facing` the camera."""
        yaw0, tilt0 = self.facing(position)
        p = Placement(model=int(model_index), position=np.asarray(position, float),
                      yaw=yaw0 if yaw is None else float(yaw), tilt=tilt0 if tilt is None else float(tilt),
                      scale=self.default_scale(V) if scale is None else float(scale))
        self._check(p, V)
        self.placements = self.placements + [p]
        if select:
            self.selected = len(self.placements) - 1
        return p

    def add_group(self, model_indices, Vs, position, *, yaw=None, tilt=None, scale=None) -> list:
        """Place several models as one (the pieces of a drawing): they share a base, the lowest
        point and footprint centre of all of them, and a group number (:attr:`Placement.group`):
        moving, turning or scaling one moves them all (:meth:`update`), and they walk together."""
        Vall = np.concatenate([np.asarray(V, float) for V in Vs])
        yaw0, tilt0 = self.facing(position)
        yaw, tilt = (yaw0 if yaw is None else float(yaw)), (tilt0 if tilt is None else float(tilt))
        base = model_base(Vall, tilt)
        scale = self.default_scale(Vall) if scale is None else float(scale)
        g = self.new_group()
        group = [Placement(model=int(i), position=np.asarray(position, float), yaw=yaw, tilt=tilt, scale=scale,
                           base=base, group=g) for i in model_indices]
        for p, V in zip(group, Vs):
            self._check(p, V)
        self.placements = self.placements + group
        self.selected = len(self.placements) - 1
        return group

    def update(self, index, V, *, position=None, yaw=None, scale=None) -> Placement:
        """Move / rotate / scale placement ``index`` (rest vertices ``V``), and the rest of its group
        with it; a refused change leaves them as they were."""
        if not 0 <= index < len(self.placements):
            raise PhotoARError(f"There is no placed model {index}.", hint="Select a placed model first.")
        p = self.placements[index]
        trial = Placement(model=p.model, position=p.position if position is None else np.asarray(position, float),
                          yaw=p.yaw if yaw is None else float(yaw), scale=p.scale if scale is None else float(scale),
                          base=p.base, tilt=p.tilt)
        self._check(trial, V)
        for j in self.members(index):
            q = self.placements[j]
            with q.hold_trait_notifications():  # observers of the placement's traits redraw
                q.position, q.yaw, q.scale = trial.position, trial.yaw, trial.scale
        return p

    def click(self, uv, model_index, V, *, copy=False) -> Placement:
        """The AR view's click: move the selected instance of the model to where the ray through
        pixel ``uv`` meets the plane (placing it if it has none); with ``copy`` (a double click)
        add another instance there (MagicToon's copy)."""
        X = self.require_plane().hit(uv)
        sel = self.selected
        if not copy and 0 <= sel < len(self.placements) and self.placements[sel].model == model_index:
            return self.update(sel, V, position=X)
        if not copy:
            for i, p in enumerate(self.placements):
                if p.model == model_index:
                    self.selected = i
                    return self.update(i, V, position=X)
        like = self.placements[sel] if copy and 0 <= sel < len(self.placements) and self.placements[sel].model == model_index else None
        return self.add(model_index, V, X, yaw=like.yaw if like else None, tilt=like.tilt if like else None,
                        scale=like.scale if like else None)

    def remove(self, index) -> None:
        """Remove placement ``index`` and the rest of its group."""
        if not 0 <= index < len(self.placements):
            raise PhotoARError(f"There is no placed model {index}.", hint="")
        gone = set(self.members(index))
        self.placements = [p for i, p in enumerate(self.placements) if i not in gone]
        self.selected = min(self.selected, len(self.placements) - 1)
