"""The pythreejs objects of the AR view, made from the arrays of :mod:`creator_nb.pipelines.ar.view`.

Each function turns one thing of the scene into three.js objects and nothing else: the view
(:class:`creator_nb.widgets.ar.view.ARView`) rebuilds them from the scene whenever it changes,
so they are a cache, never a state of their own.
"""
from __future__ import annotations

import numpy as np
import pythreejs as p3

from creator_nb.pictures.view_setup import PLAIN_COLOR
from creator_nb.pipelines.ar import view as drawn
from creator_nb.widgets.three import model_geometry, model_texture, set_surface

__all__ = ["model_look", "shown_geometry", "set_shape", "grid_lines", "occluder", "shadow_mesh", "place_shadow",
           "path_lines", "walk_lines", "photo_mesh", "walk_action", "shadow_map"]

#: Quaternion (xyzw) laying a three.js plane (in its x-y) on the floor (x-z), facing up.
_FLAT = (-np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5))


def model_look(model) -> p3.MeshLambertMaterial:
    """The material of ``model`` in the photo: its texture, else the plain colour; transparent (at
    full opacity) so three draws it after the photo and the depth-only occluder."""
    if model.texture is not None and model.UV is not None:
        return p3.MeshLambertMaterial(map=model_texture(model), side="DoubleSide", transparent=True)
    return p3.MeshLambertMaterial(color=PLAIN_COLOR, transparent=True)


def set_shape(geom, V, F) -> bool:
    """Put vertices ``V (n, 3)`` (and their normals) into ``geom`` in place; False (nothing done)
    when ``geom`` has another vertex count."""
    if len(V) != len(geom.attributes["position"].array):
        return False
    with geom.hold_sync():
        set_surface(geom, V, F)
    return True


def shown_geometry(model, V) -> p3.BufferGeometry:
    """A new geometry of ``model`` showing vertices ``V (n, 3)`` (posed, moved)."""
    geom = model_geometry(model)
    set_surface(geom, V, model.F)
    return geom


def grid_lines(plane) -> p3.LineSegments:
    P = drawn.grid_segments(plane)
    return p3.LineSegments(p3.BufferGeometry(attributes={"position": p3.BufferAttribute(P, normalized=False)}),
                           p3.LineBasicMaterial(color="#5ad8ff", transparent=True, opacity=0.6), name="grid")


def occluder(plane) -> p3.Mesh | None:
    """The depth-only mesh (``colorWrite`` off, drawn first) hiding model parts behind real objects."""
    made = drawn.occluder_mesh(plane)
    if made is None:
        return None
    Vw, F = made
    geom = p3.BufferGeometry(index=p3.BufferAttribute(F.ravel(), normalized=False),
                             attributes={"position": p3.BufferAttribute(Vw, normalized=False)})
    mesh = p3.Mesh(geom, p3.MeshBasicMaterial(colorWrite=False, side="DoubleSide"), name="occluder")
    mesh.renderOrder = -1
    return mesh


def shadow_map() -> p3.DataTexture:
    return p3.DataTexture(data=drawn.shadow_texture(), format="RGBAFormat", type="UnsignedByteType",
                          magFilter="LinearFilter", minFilter="LinearFilter")


def shadow_mesh(texture, name) -> p3.Mesh:
    """A unit square on the floor showing the contact shadow ``texture`` (placed by :func:`place_shadow`,
    so a moving pose only moves and scales it)."""
    return p3.Mesh(p3.PlaneBufferGeometry(width=2, height=2),
                   p3.MeshBasicMaterial(map=texture, transparent=True, depthWrite=False, opacity=0.6),
                   name=name, quaternion=_FLAT)


def place_shadow(mesh, p, V_rest, V_shown=None) -> None:
    """Move and scale a shadow mesh under placement ``p`` of a model (rest ``V_rest``, shown ``V_shown``)."""
    c, r = drawn.shadow_footprint(p, V_rest, V_shown)
    with mesh.hold_sync():
        mesh.position = (float(c[0]), drawn.LIFT["shadow"], float(c[1]))
        mesh.scale = (float(r[0]), float(r[1]), 1.0)


def path_lines(plane, pixels) -> p3.LineSegments | None:
    seg = drawn.path_segments(plane, pixels)
    if seg is None:
        return None
    return p3.LineSegments(p3.BufferGeometry(attributes={"position": p3.BufferAttribute(seg, normalized=False)}),
                           p3.LineBasicMaterial(color="#ffcc33"), name="path")


def walk_lines(p, name) -> p3.LineSegments | None:
    """Placement ``p``'s walk as a line (its path as walked, over the plane at its heights)."""
    seg = drawn.walk_segments(p)
    if seg is None:
        return None
    return p3.LineSegments(p3.BufferGeometry(attributes={"position": p3.BufferAttribute(seg, normalized=False)}),
                           p3.LineBasicMaterial(color="#ff8a3d", transparent=True, opacity=0.8), name=name)


def photo_mesh(plane, setup) -> p3.Mesh:
    """The photo on a rectangle facing the camera (``setup``: :func:`creator_nb.pipelines.ar.view.camera_setup`).

    It neither tests nor writes depth, and the models are drawn in three's transparent pass, after
    every opaque object, so the photo never covers them whatever the draw order (three r97's
    ``Scene.background`` takes only a colour)."""
    tex = p3.DataTexture(data=np.ascontiguousarray(np.flipud(plane.photo)), format="RGBAFormat",
                         type="UnsignedByteType", magFilter="LinearFilter", minFilter="LinearFilter",
                         generateMipmaps=False)
    sx, sy = setup["photo_size"]
    return p3.Mesh(p3.PlaneBufferGeometry(width=sx, height=sy),
                   p3.MeshBasicMaterial(map=tex, depthTest=False, depthWrite=False),
                   position=tuple(setup["photo_position"]), quaternion=tuple(setup["quaternion"]),
                   name="photo", renderOrder=-2, frustumCulled=False)


def walk_action(mesh, p, V) -> p3.AnimationAction:
    """A looping AnimationAction moving ``mesh`` as placement ``p``'s walk moves it (rest vertices ``V``)."""
    times, pos, quat = drawn.walk_keys(p, V)
    tracks = [p3.VectorKeyframeTrack(name=".position", times=times, values=pos.ravel()),
              p3.QuaternionKeyframeTrack(name=".quaternion", times=times, values=quat.ravel())]
    anim = p3.AnimationClip(tracks=tracks, duration=float(times[-1]))
    mixer = p3.AnimationMixer(rootObject=mesh)
    return p3.AnimationAction(mixer, anim, mesh, loop="LoopRepeat")
