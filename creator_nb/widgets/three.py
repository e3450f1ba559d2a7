"""The three.js pieces every 3-D view builds the same way (pythreejs, three r97).

* geometry: :func:`model_geometry` (position, normal, index, uv), :func:`skinned_geometry`
  (also color, skinIndex, skinWeight), :func:`set_surface` (new vertices in place: a new
  geometry costs 2-3x more in the browser), :func:`line_geometry` (a polyline);
* materials: :func:`surface_material` (a model's texture or plain colour, Lambert or
  toon, optionally skinned), :func:`handle_material` (drawn through the model, last),
  :func:`hover_color`;
* textures: :func:`image_texture` (an RGBA image, top row first), :func:`model_texture`;
* skeletons and shapes: :func:`rest_bones` (a skeleton's bones at rest, as a hierarchy),
  :func:`rod` (a tapered cylinder between two points);
* pickers: :data:`SENTINEL` and :func:`same_point`.

Normals come from numpy (:func:`creator_nb.pipelines.view.surface_arrays`) and are sent
with the positions: three's ``computeVertexNormals`` is lost when it runs before a page
connects. Arrays go as float32 (uint32 indices), binary buffers.
"""
from __future__ import annotations

import weakref

import numpy as np
import pythreejs as p3
from scipy.spatial.transform import Rotation

from creator_nb.pictures.view_setup import PLAIN_COLOR, TOON_SHININESS
from creator_nb.pipelines.view import skin_arrays, surface_arrays

__all__ = ["HANDLE_RENDER_ORDER", "SENTINEL", "handle_material", "has_uv", "hover_color", "image_texture",
           "line_geometry", "model_geometry", "model_texture", "rest_bones", "rod", "same_point", "set_surface",
           "skinned_geometry", "surface_material"]

#: A picker point no real pick produces: written into a picker before the next
#: event so that an event at the very same point still counts as a change.
SENTINEL = (1e30, 1e30, 1e30)

#: Draw handles after everything else and through the model.
HANDLE_RENDER_ORDER = 1000


def same_point(a, b) -> bool:
    """Whether two points (3,) (either may be None) are the same (``np.allclose``)."""
    return a is not None and b is not None and np.allclose(np.asarray(a, float), np.asarray(b, float))


# -- geometry -------------------------------------------------------------------------------
def _attribute(array, dtype=np.float32) -> p3.BufferAttribute:
    return p3.BufferAttribute(np.ascontiguousarray(array, dtype=dtype), normalized=False)


def has_uv(model) -> bool:
    """Whether ``model`` has one uv per vertex."""
    return model.UV is not None and len(model.UV) == len(model.V)


#: model -> {"index" | "uv": (the model's array, the BufferAttribute made of it)}: the triangles and
#: uv of a model go to the page once, and every geometry of it (a rig's skinned one, a rebuilt one)
#: shares them. Only arrays nothing writes in place are shared (positions and normals are replaced
#: in place as a model moves, and two views of one model must not move each other's).
_ATTRIBUTES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _model_attribute(model, name: str, source, make) -> p3.BufferAttribute:
    try:
        held = _ATTRIBUTES.setdefault(model, {})
    except TypeError:   # pragma: no cover - an object without weak references
        return make()
    old = held.get(name)
    if old is not None and old[0] is source and old[1].comm is not None:
        return old[1]
    attribute = make()
    held[name] = (source, attribute)
    return attribute


def _index_attribute(model) -> p3.BufferAttribute:
    return _model_attribute(model, "index", model.F, lambda: _attribute(np.asarray(model.F).ravel(), np.uint32))


def _uv_attribute(model) -> p3.BufferAttribute:
    return _model_attribute(model, "uv", model.UV, lambda: _attribute(model.UV))


def model_geometry(model) -> p3.BufferGeometry:
    """A BufferGeometry with position, normal, index and (when the model has them) uv of ``model``.

    The index and uv attributes are the model's own widgets while its ``F`` and ``UV`` stay the same
    arrays (the page has them already); position and normal are new.
    """
    position, normal = surface_arrays(model.V, model.F)
    attributes = {"position": _attribute(position), "normal": _attribute(normal)}
    if has_uv(model):
        attributes["uv"] = _uv_attribute(model)
    return p3.BufferGeometry(index=_index_attribute(model), attributes=attributes)


def skinned_geometry(model) -> p3.BufferGeometry:
    """BufferGeometry of a rigged model: position, normal, uv, color (white), skinIndex, skinWeight.

    Every attribute a SkinnedMesh may need is there when it is created (three r97 does not
    add them later); a model without uv gets zeros.
    """
    position, normal = surface_arrays(model.V, model.F)
    index, weight = skin_arrays(model.W)
    n = len(position)
    uv = _uv_attribute(model) if has_uv(model) and len(model.UV) == n else _attribute(np.zeros((n, 2)))
    return p3.BufferGeometry(
        index=_index_attribute(model),
        attributes={"position": _attribute(position), "normal": _attribute(normal), "uv": uv,
                    "color": _attribute(np.ones((n, 3))), "skinIndex": _attribute(index),
                    "skinWeight": _attribute(weight)})


def set_surface(geometry: p3.BufferGeometry, V, F) -> None:
    """Replace ``geometry``'s position and normal arrays in place with vertices ``V`` (n, 3) of triangles ``F``."""
    position, normal = surface_arrays(V, F)
    geometry.attributes["position"].array = position
    geometry.attributes["normal"].array = normal


def line_geometry(P, **attributes) -> p3.BufferGeometry:
    """A BufferGeometry of points ``P`` (k, 3) for a Line / LineLoop / LineSegments (extra float32 attributes too)."""
    return p3.BufferGeometry(attributes={"position": _attribute(P),
                                         **{k: _attribute(v) for k, v in attributes.items()}})


# -- textures and materials -----------------------------------------------------------------
def image_texture(image, **kwargs) -> p3.DataTexture:
    """A DataTexture of an RGBA ``image`` (h, w, 4) uint8 whose row 0 is the top.

    DataTexture puts data row 0 at v = 0 (the bottom), so the rows are flipped. ``kwargs``
    go to the DataTexture (e.g. ``generateMipmaps=False``).
    """
    img = np.ascontiguousarray(np.flipud(np.asarray(image)), dtype=np.uint8)
    return p3.DataTexture(data=img, format="RGBAFormat", type="UnsignedByteType",
                          magFilter="LinearFilter", minFilter="LinearFilter", **kwargs)


#: What the page computes and writes back for every object it makes (three's matrices; a Mesh's
#: ``morphTargetInfluences``, which three leaves undefined and pythreejs sends as []; the upload
#: count ``version`` of each array and texture). ipywidgets echoed
#: each write to the page again: per object a message, a state change and a redraw there (a rig makes
#: some fifty objects) with nothing new in it. Nothing here reads them from the page, so no echo.
PAGE_COMPUTED = {p3.Object3D: ("matrix", "matrixWorld", "modelViewMatrix", "normalMatrix"),
                 p3.Mesh: ("morphTargetInfluences",), p3.SkinnedMesh: ("morphTargetInfluences",),
                 p3.BufferAttribute: ("version",), p3.Texture: ("version",), p3.DataTexture: ("version",)}
for _cls, _names in PAGE_COMPUTED.items():
    for _name in _names:
        _cls.class_traits()[_name].metadata["echo_update"] = False


#: model -> (its texture array, the DataTexture made of it): a new material (the skinned one of a
#: rig, a display mode) reuses the texture already in the page instead of sending the image again.
_TEXTURES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def model_texture(model) -> p3.DataTexture | None:
    """The model's texture for three.js; None for a model that cannot show one (no image or no uv).

    The same DataTexture widget while ``model.texture`` is the same array (a new image is a new
    array: the trait is replaced, never written in place), so materials made later share it.
    """
    if model.texture is None or np.asarray(model.texture).size == 0 or not has_uv(model):
        return None
    img = model.texture
    try:
        held = _TEXTURES.get(model)
    except TypeError:   # pragma: no cover - an object without weak references
        return image_texture(img)
    if held is not None and held[0] is img and held[1].comm is not None:
        return held[1]
    tex = image_texture(img)
    _TEXTURES[model] = (img, tex)
    return tex


def surface_material(model, *, toon: bool = False, skinning: bool = False):
    """The material a model is shown with: its texture (white multiplies it) or the plain colour.

    Parameters
    ----------
    model : creator_nb.model.scene.Model
    toon : bool
        Tone-based shading (MagicToon's regions) instead of smooth Lambert shading.
    skinning : bool
        For a SkinnedMesh (three r97 cannot switch a material to skinning later).
    """
    tex = model_texture(model)
    look = {"map": tex, "color": "#ffffff"} if tex is not None else {"color": PLAIN_COLOR}
    if skinning:
        look["skinning"] = True
    if toon:
        # pythreejs syncs `defines` over three's own, which drops TOON: the material would be plain Phong
        return p3.MeshToonMaterial(shininess=TOON_SHININESS, defines={"TOON": ""}, **look)
    return p3.MeshLambertMaterial(**look)


def handle_material(color="#ff7a00", opacity=0.95, basic_type=p3.MeshBasicMaterial, **kw):
    """A material for handles that are always visible (no depth test, drawn last)."""
    return basic_type(color=color, depthTest=False, depthWrite=False, transparent=True,
                      opacity=opacity, **kw)


def hover_color(color: str, amount: float = 0.55) -> str:
    """``color`` (``'#rrggbb'``) mixed ``amount`` of the way to white: a handle under the pointer."""
    c = np.array([int(color[i:i + 2], 16) for i in (1, 3, 5)], dtype=np.float64)
    c = np.round(c + amount * (255.0 - c)).astype(int)
    return "#" + "".join(f"{v:02x}" for v in c)


# -- skeletons ---------------------------------------------------------------------------------
def rest_bones(skeleton, extras=None) -> list:
    """Bones of ``skeleton`` in the rest pose, named as its joints, each holding its child bones.

    Parameters
    ----------
    skeleton : creator_nb.model.skeleton.Skeleton
        ``J (k, 3)`` rest positions, ``P (k,)`` parents (-1 for the root).
    extras : callable(j) -> list of Object3D, optional
        More children of bone ``j`` (handles that follow it), put before its child bones.

    Returns
    -------
    list of pythreejs.Bone
        In joint order (what a Skeleton's ``skinIndex`` refers to); the root's position is
        its rest position, every other bone's is relative to its parent.
    """
    J, P = np.asarray(skeleton.J), np.asarray(skeleton.P)
    bones = [p3.Bone(name=name, position=tuple(float(v) for v in (J[j] if P[j] < 0 else J[j] - J[P[j]])))
             for j, name in enumerate(skeleton.names)]
    for j, bone in enumerate(bones):
        own = tuple(extras(j)) if extras is not None else ()
        bone.children = own + tuple(bones[c] for c in np.flatnonzero(P == j))
    return bones


# -- shapes ------------------------------------------------------------------------------------
def rod(a, b, radius_top: float, radius_bottom: float, material, *, radial_segments: int = 6,
        **kwargs) -> p3.Mesh:
    """A cylinder from point ``a`` (3,) (its bottom) to ``b`` (3,) (its top), drawn as a handle."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    length = float(np.linalg.norm(d)) or 1e-6
    turn = Rotation.align_vectors([d / length], [[0.0, 1.0, 0.0]])[0]
    mesh = p3.Mesh(p3.CylinderBufferGeometry(radiusTop=radius_top, radiusBottom=radius_bottom, height=length,
                                             radialSegments=radial_segments),
                   material, position=tuple(float(v) for v in (a + b) / 2),
                   quaternion=tuple(float(v) for v in turn.as_quat()), **kwargs)
    mesh.renderOrder = HANDLE_RENDER_ORDER
    return mesh
