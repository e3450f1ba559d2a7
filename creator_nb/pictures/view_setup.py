"""The camera and the lights every view of a scene uses, declared once.

The live viewport (:mod:`creator_nb.widgets.view.viewport`, three.js through
pythreejs) and the static renderer (:mod:`creator_nb.pictures.render`) both build their
camera and lights from these values, so a notebook figure shows a model the
way the app does.

Lights follow three.js r97 (the version pythreejs ships) without physically
correct lights and without gamma: a directional light of intensity ``i``
adds ``albedo * i * max(n . l, 0)`` (Lambert) and an ambient light of
intensity ``a`` adds ``albedo * a``. Directional lights shine from their
position towards the origin and stay fixed in the world when the camera orbits.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from creator_nb.constants import ZERO_NORM

__all__ = ["Camera", "motion_camera", "DirectionalLight", "Lights", "DEFAULT_CAMERA", "DEFAULT_LIGHTS",
           "AMBIENT_ONLY", "BACKGROUND", "TOON_SHININESS", "TOON_SPECULAR"]


@dataclass(frozen=True)
class Camera:
    """A perspective camera looking at ``target``.

    Parameters
    ----------
    position, target, up : (3,) tuple of float
        World units; ``up`` need not be orthogonal to the view direction.
    fov : float
        Vertical field of view in degrees.
    near, far : float
        Clipping distances along the view direction.
    """

    position: tuple = (0.0, 0.0, 3.6)
    target: tuple = (0.0, 0.0, 0.0)
    up: tuple = (0.0, 1.0, 0.0)
    fov: float = 38.0
    near: float = 0.01
    far: float = 100.0

    def orbit(self, elevation: float = 0.0, azimuth: float = 0.0) -> "Camera":
        """This camera turned around its target, as dragging in the viewport does.

        Parameters
        ----------
        elevation : float
            Degrees above the horizontal plane through the target (y is up).
        azimuth : float
            Degrees around the vertical axis; positive turns the camera
            towards +x (the model's right side comes into view).
        """
        p, t = np.asarray(self.position, float), np.asarray(self.target, float)
        r = float(np.linalg.norm(p - t))
        el, az = np.radians(elevation), np.radians(azimuth)
        d = np.array([np.cos(el) * np.sin(az), np.sin(el), np.cos(el) * np.cos(az)])
        return replace(self, position=tuple(t + r * d), up=(0.0, 1.0, 0.0))

    def fit(self, models, margin: float = 1.08, aspect: float = 1.0) -> "Camera":
        """This camera, moved along its view direction to frame the models' bounding sphere.

        Parameters
        ----------
        models : Model, list of Model, Scene, (n, 3) array of points, or a list of them
            To frame a motion, pass every frame (posed models or vertex
            arrays): the picture then holds the model all the way through
            (a raised arm, a jump's peak), not just at rest. See
            :func:`motion_camera`.
        margin : float
            Empty space around the models (1 = the sphere touches the frame).
        aspect : float
            Width / height of the picture (the narrower side decides).
        """
        if hasattr(models, "models") and not hasattr(models, "V"):
            models = models.models
        if hasattr(models, "V"):
            models = [models]
        if isinstance(models, np.ndarray):
            P = np.asarray(models, float).reshape(-1, 3)
        else:
            P = np.vstack([np.asarray(getattr(m, "V", m), float).reshape(-1, 3) for m in models]
                          or [np.zeros((1, 3))])
        lo, hi = P.min(axis=0), P.max(axis=0)
        centre = (lo + hi) / 2
        radius = max(float(np.linalg.norm(P - centre, axis=1).max()), 1e-9)
        half = np.radians(self.fov) / 2
        half = min(half, np.arctan(np.tan(half) * aspect))
        dist = margin * radius / np.sin(half)
        d = np.asarray(self.position, float) - np.asarray(self.target, float)
        d = d / np.linalg.norm(d)
        return replace(self, target=tuple(centre), position=tuple(centre + dist * d),
                       near=max(min(self.near, dist / 100), 1e-4), far=max(self.far, 3 * dist))

    def view_matrix(self) -> np.ndarray:
        """(4, 4) world -> camera matrix (camera looks down its -z axis)."""
        p, t = np.asarray(self.position, float), np.asarray(self.target, float)
        z = p - t
        z = z / np.linalg.norm(z)
        x = np.cross(np.asarray(self.up, float), z)
        if np.linalg.norm(x) < ZERO_NORM:          # looking straight along up
            x = np.cross([0.0, 0.0, 1.0], z)
        x = x / np.linalg.norm(x)
        y = np.cross(z, x)
        M = np.eye(4)
        M[:3, :3] = np.stack([x, y, z])
        M[:3, 3] = -M[:3, :3] @ p
        return M


@dataclass(frozen=True)
class DirectionalLight:
    """White light shining from ``position`` towards the origin."""

    position: tuple
    intensity: float
    color: str = "#ffffff"

    @property
    def direction(self) -> np.ndarray:
        """(3,) unit vector from the surface towards the light."""
        d = np.asarray(self.position, float)
        return d / np.linalg.norm(d)


@dataclass(frozen=True)
class Lights:
    """An ambient term plus directional lights."""

    ambient: float = 0.5
    directional: tuple = ()
    ambient_color: str = "#ffffff"


#: The viewport's camera pose (three.js PerspectiveCamera).
DEFAULT_CAMERA = Camera()
#: The viewport's lights: a key light above right in front, a weak fill from behind below left.
DEFAULT_LIGHTS = Lights(ambient=0.5, directional=(
    DirectionalLight(position=(2.5, 4.0, 6.0), intensity=0.6),
    DirectionalLight(position=(-3.0, -1.0, -4.0), intensity=0.25)))
#: Only ambient light of intensity one: every surface shows its albedo exactly.
AMBIENT_ONLY = Lights(ambient=1.0, directional=())
#: The viewport's clear colour.
BACKGROUND = "#f6f5ef"
#: Toon material: Blinn-Phong shininess and (grey) specular colour (three's default 0x111111).
TOON_SHININESS = 4.0
TOON_SPECULAR = 0x11 / 255.0
#: Colour of a model without a texture (a loaded mesh): the viewport's plain material, the renderer's albedo.
PLAIN_COLOR = "#bfbfbf"


def motion_camera(camera, frames, margin: float = 1.08, aspect: float = 1.0) -> "Camera":
    """``camera`` moved along its view direction to frame every frame of a motion.

    Parameters
    ----------
    camera : Camera
        Gives the view direction (an orbit of :data:`DEFAULT_CAMERA`, say).
    frames : iterable of (n, 3) arrays or models
        The posed vertices of every frame shown (or of the whole clip).
    margin, aspect
        As for :meth:`Camera.fit`.

    Returns
    -------
    Camera
        One camera for all the frames, so they compare and none leaves the picture.
    """
    return camera.fit(list(frames), margin=margin, aspect=aspect)
