"""glTF 2.0 binary (.glb) export of rigged, animated models, and a reader that poses them.

:func:`export_glb` writes every model of a scene as a textured mesh; a rigged
model also gets a skin (a joint node hierarchy in the rest pose, inverse bind
matrices, the top four influences per vertex) and every clip that animates it
becomes a glTF animation (joint rotation and root translation channels, plus
the whole-model transform on the model's armature node). A rigged model that
no clip with bone keys animates keeps the pose it shows (``model.pose``, set
by hand in the Rig view) as its joint nodes' rotations and the root's
translation, so any viewer shows that pose while the inverse bind matrices
stay the rest pose's (see :func:`still_posed_models`). A model without a
skeleton whose deformation is given as frames is written with morph targets
and a weights animation instead. The traps listed by the Khronos validator are
avoided: min/max on positions and times, 4-byte aligned accessors, buffer view
targets only on vertex data, quaternions ``(x, y, z, w)``, metallic 0, the V
texture coordinate flipped (glTF's origin is the top left).

:func:`read_glb` and :func:`pose_glb` read a file back and evaluate its skin
and animation independently of the writer's code path (node transforms,
LINEAR sampling with slerp, inverse bind matrices, joints and weights), so
tests can compare the file against numpy skinning.
"""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pygltflib as gl
from PIL import Image
from scipy.spatial.transform import Rotation

from creator_nb.constants import ZERO_NORM
from creator_nb.algorithms.motion.interpolate import sample_keys
from creator_nb.algorithms.rig.skinning import (  # influences per vertex in the file
    INFLUENCES,
    strongest_influences,
)
from creator_nb.errors import ExportError
from creator_nb.io.atomic import write_atomic

__all__ = ["export_glb", "glb_bytes", "read_glb", "pose_glb", "export_mesh", "still_posed_models",
           "INFLUENCES", "GlbBuilder", "add_material", "key_arrays", "unit_normals"]

_FLOAT, _UBYTE, _USHORT, _UINT = gl.FLOAT, gl.UNSIGNED_BYTE, gl.UNSIGNED_SHORT, gl.UNSIGNED_INT
_ARRAY, _ELEMENT = gl.ARRAY_BUFFER, gl.ELEMENT_ARRAY_BUFFER


class GlbBuilder:
    """Accumulates binary data and accessors for one GLB (this module's and the AR export's)."""

    def __init__(self):
        self.g = gl.GLTF2(asset=gl.Asset(version="2.0", generator="creator_nb"))
        self.g.scenes = [gl.Scene(nodes=[])]
        self.g.scene = 0
        self.blob = bytearray()

    def view(self, data: bytes, target=None) -> int:
        while len(self.blob) % 4:
            self.blob.append(0)
        bv = gl.BufferView(buffer=0, byteOffset=len(self.blob), byteLength=len(data))
        if target is not None:
            bv.target = target
        self.blob.extend(data)
        self.g.bufferViews.append(bv)
        return len(self.g.bufferViews) - 1

    def accessor(self, arr, kind, target=None, minmax=False, normalized=None) -> int:
        arr = np.ascontiguousarray(arr)
        ctype = {np.dtype(np.float32): _FLOAT, np.dtype(np.uint8): _UBYTE,
                 np.dtype(np.uint16): _USHORT, np.dtype(np.uint32): _UINT}[arr.dtype]
        v = self.view(arr.tobytes(), target)
        count = arr.shape[0]
        acc = gl.Accessor(bufferView=v, byteOffset=0, componentType=ctype, count=int(count),
                          type=kind)
        if minmax:
            flat = arr.reshape(count, -1)
            acc.min = [float(x) for x in flat.min(axis=0)]
            acc.max = [float(x) for x in flat.max(axis=0)]
        if normalized:
            acc.normalized = True
        self.g.accessors.append(acc)
        return len(self.g.accessors) - 1

    def indices(self, F, n_vertices: int) -> int:
        """Accessor of triangles ``F (m, 3)``: uint16 while ``n_vertices`` fit (65535 stays
        free, glTF's primitive restart value), else uint32."""
        dtype = np.uint16 if n_vertices < 65535 else np.uint32
        return self.accessor(np.asarray(F).astype(dtype).reshape(-1), "SCALAR", _ELEMENT)

    def joints(self, J4, n_joints: int) -> int:
        """Accessor of ``JOINTS_0`` ``(n, 4)``: uint8 for up to 255 joints, else uint16."""
        dtype = np.uint8 if n_joints <= 255 else np.uint16
        return self.accessor(np.asarray(J4).astype(dtype), "VEC4", _ARRAY)

    def node(self, **kw) -> int:
        self.g.nodes.append(gl.Node(**kw))
        return len(self.g.nodes) - 1

    def finish(self) -> bytes:
        while len(self.blob) % 4:
            self.blob.append(0)
        self.g.buffers = [gl.Buffer(byteLength=len(self.blob))]
        self.g.set_binary_blob(bytes(self.blob))
        return b"".join(self.g.save_to_bytes())


def _png(texture) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(texture, dtype=np.uint8), "RGBA").save(buf, format="PNG")
    return buf.getvalue()


def unit_normals(V, F):
    """Unit vertex normals ``(n, 3) float32`` of ``V (n, 3)``, ``F (m, 3)``; +z where none is defined."""
    from creator_nb.algorithms.mesh.normals import vertex_normals
    N = np.asarray(vertex_normals(V, F), dtype=float)
    n = np.linalg.norm(N, axis=1, keepdims=True)
    N = np.where(n > ZERO_NORM, N / np.where(n > ZERO_NORM, n, 1.0), [0.0, 0.0, 1.0])
    return N.astype(np.float32)


def add_material(b: GlbBuilder, model) -> int:
    """Add ``model``'s material (its texture, or plain grey) to ``b``; returns its index."""
    pbr = gl.PbrMetallicRoughness(metallicFactor=0.0, roughnessFactor=0.9)
    if model.texture is not None and model.UV is not None:
        v = b.view(_png(model.texture))
        b.g.images.append(gl.Image(bufferView=v, mimeType="image/png"))
        if not b.g.samplers:
            b.g.samplers.append(gl.Sampler(magFilter=9729, minFilter=9987, wrapS=33071, wrapT=33071))
        b.g.textures.append(gl.Texture(source=len(b.g.images) - 1, sampler=0))
        pbr.baseColorTexture = gl.TextureInfo(index=len(b.g.textures) - 1)
    else:
        pbr.baseColorFactor = [0.8, 0.8, 0.8, 1.0]
    b.g.materials.append(gl.Material(name=model.name, pbrMetallicRoughness=pbr, doubleSided=True))
    return len(b.g.materials) - 1


def _clips_for(model, clips):
    skel = model.skeleton
    out = []
    for c in clips:
        if not hasattr(c, "joint_names"):
            continue                      # a plain dict from an old file
        if not c.drives(model):
            continue
        if c.n_keys and (skel is None or list(c.joint_names) != list(skel.names)):
            if c.target == model.name:
                raise ExportError(f"clip {c.name!r} animates joints {c.joint_names[:3]}... but model "
                                  f"{model.name!r} has {'no skeleton' if skel is None else 'others'}.",
                                  "Retarget the clip onto the model's skeleton first.")
            continue
        if c.is_empty:
            continue
        out.append(c)
    return out


def _still_pose(model, clips):
    """The pose a rigged model's joint nodes carry in the file, or None for the rest pose.

    It is ``model.pose`` when it is not the rest pose and none of ``clips``
    (the model's exported clips) has bone keys: then the model shows that pose
    in every view (see :func:`creator_nb.pipelines.animate.playback.pose_at`), and a clip's
    joint channels would otherwise override it.
    """
    pose = model.pose
    if not model.is_rigged or pose is None or pose.rotations is None or pose.is_identity():
        return None
    if pose.rotations.shape != (model.skeleton.k, 4) or any(c.n_keys for c in clips):
        return None
    return pose


def _exported(scene, clips):
    """The models a file holds and the clips it considers."""
    models = list(getattr(scene, "models", [scene]))
    if clips is None:
        clips = list(getattr(scene, "clips", []))
    models = [m for m in models if m.V is not None and m.F is not None and len(m.F)]
    return models, clips


def still_posed_models(scene, clips=None) -> list:
    """Names of the models whose file shows their own pose rather than the rest pose.

    Parameters
    ----------
    scene : Scene or Model
    clips : list of Clip, optional
        As for :func:`export_glb`.

    Returns
    -------
    list of str
        The rigged models that are posed (``model.pose`` is not the rest
        pose) and that no exported clip with bone keys animates.
    """
    models, clips = _exported(scene, clips)
    return [m.name for m in models if _still_pose(m, _clips_for(m, clips)) is not None]


def key_arrays(clip):
    """Times and values to write: the keys themselves (linear) or the baked frames."""
    if clip.interpolation == "linear":
        return (clip.times, clip.rotations, clip.root_translation, clip.model_times,
                clip.model_position, clip.model_rotation, clip.model_scale)
    b = clip.bake()
    t = b["times"]
    return (t if clip.n_keys else clip.times, b.get("rotations", clip.rotations),
            b.get("root_translation", clip.root_translation),
            t if len(clip.model_times) else clip.model_times, b.get("position", clip.model_position),
            b.get("rotation", clip.model_rotation), b.get("scale", clip.model_scale))


def _node_translation(clip, position, rotation, scale, node_pivot):
    """Translation keys of a pivot node at ``node_pivot`` that reproduce the clip's transform.

    ``x -> R S (x - c) + c + p`` for the clip's pivot ``c`` equals
    ``T(a) R S T(-node_pivot)`` with ``a = c + p - R S (c - node_pivot)``
    (exactly ``c + p`` when the pivots agree).
    """
    if not len(position):
        return position
    c = np.asarray(clip.pivot, float)
    d = (c - node_pivot)[None] * scale
    return c + position - Rotation.from_quat(rotation).apply(d)


def glb_bytes(scene, clips=None, morph=None) -> bytes:
    """The GLB file for a scene (see :func:`export_glb`), as bytes."""
    models, clips = _exported(scene, clips)
    morph = morph or {}
    if not models:
        raise ExportError("There is no model to export.", "Make a 3D model first.")
    b = GlbBuilder()
    anims = {}   # clip name -> (samplers, channels)

    def channel(clip, node, path, times, values):
        if not len(times):
            return
        name = clip.name
        while name in anims and anims[name][2] is not clip:
            name += "'"
        samplers, channels, _ = anims.setdefault(name, ([], [], clip))
        ti = b.accessor(np.asarray(times, np.float32), "SCALAR", minmax=True)
        vals = np.asarray(values, np.float32)
        vi = b.accessor(vals, {3: "VEC3", 4: "VEC4"}[vals.shape[-1]])
        samplers.append(gl.AnimationSampler(input=ti, output=vi, interpolation="LINEAR"))
        channels.append(gl.AnimationChannel(sampler=len(samplers) - 1,
                                            target=gl.AnimationChannelTarget(node=node, path=path)))

    for model in models:
        V = np.asarray(model.V, float)
        F = np.asarray(model.F)
        attrs = gl.Attributes(POSITION=b.accessor(V.astype(np.float32), "VEC3", _ARRAY, minmax=True),
                              NORMAL=b.accessor(unit_normals(V, F), "VEC3", _ARRAY))
        if model.UV is not None and len(model.UV) == len(V):
            uv = np.asarray(model.UV, float).copy()
            uv[:, 1] = 1.0 - uv[:, 1]
            attrs.TEXCOORD_0 = b.accessor(uv.astype(np.float32), "VEC2", _ARRAY)
        indices = b.indices(F, len(V))
        prim = gl.Primitive(attributes=attrs, indices=indices, material=add_material(b, model), mode=4)
        mesh = gl.Mesh(name=model.name, primitives=[prim])
        b.g.meshes.append(mesh)
        mesh_index = len(b.g.meshes) - 1
        my_clips = _clips_for(model, clips)
        # the whole model turns and scales about its clip's pivot: a node at the pivot, the model under it
        pivot = next((np.asarray(c.pivot, float) for c in my_clips if len(c.model_times)), np.zeros(3))
        rigged = model.skeleton is not None and model.W is not None and model.skeleton.k \
            and model.W.shape == (len(V), model.skeleton.k)
        if rigged:
            skel = model.skeleton
            J, P = np.asarray(skel.J, float), np.asarray(skel.P)
            J4, W4 = strongest_influences(model.W, dtype=np.float32)   # float32 rows sum to 1
            attrs.JOINTS_0 = b.joints(J4, skel.k)
            attrs.WEIGHTS_0 = b.accessor(W4, "VEC4", _ARRAY)
            armature = b.node(name=f"{model.name} armature", children=[])
            joint_nodes = []
            for j in range(skel.k):
                rel = J[j] if P[j] < 0 else J[j] - J[P[j]]
                joint_nodes.append(b.node(name=skel.names[j], translation=[float(x) for x in rel]))
            for j in range(skel.k):
                kids = [joint_nodes[c] for c in np.flatnonzero(P == j)]
                if kids:
                    b.g.nodes[joint_nodes[j]].children = kids
            still = _still_pose(model, my_clips)
            if still is not None:
                # the nodes' own TRS hold the pose: local rotations about each joint, the root moved
                q = np.asarray(still.rotations, float)
                for j in np.flatnonzero((q[:, :3] != 0).any(axis=1) | (q[:, 3] <= 0)):
                    b.g.nodes[joint_nodes[j]].rotation = [float(x) for x in q[j]]
                r = skel.root
                b.g.nodes[joint_nodes[r]].translation = [float(x) for x in J[r] + still.root_translation]
            if np.any(pivot != 0):
                offset = b.node(name=f"{model.name} pivot", translation=[float(-x) for x in pivot],
                                children=[joint_nodes[skel.root]])
                b.g.nodes[armature].children = [offset]
            else:
                b.g.nodes[armature].children = [joint_nodes[skel.root]]
            ibm = np.tile(np.eye(4), (skel.k, 1, 1))
            ibm[:, :3, 3] = -J                 # rest joints are unrotated: inverse bind = T(-J)
            ibm_acc = b.accessor(np.transpose(ibm, (0, 2, 1)).reshape(-1, 16).astype(np.float32),
                                 "MAT4")
            b.g.skins.append(gl.Skin(name=model.name, joints=joint_nodes, skeleton=joint_nodes[skel.root],
                                     inverseBindMatrices=ibm_acc))
            mesh_node = b.node(name=model.name, mesh=mesh_index, skin=len(b.g.skins) - 1)
            b.g.scenes[0].nodes += [mesh_node, armature]
            for clip in my_clips:
                times, rots, roots, mt, mp, mr, ms = key_arrays(clip)
                if len(times):
                    for j in range(skel.k):
                        channel(clip, joint_nodes[j], "rotation", times, rots[:, j])
                    channel(clip, joint_nodes[skel.root], "translation", times,
                            J[skel.root][None] + roots)
                channel(clip, armature, "translation", mt, _node_translation(clip, mp, mr, ms, pivot))
                channel(clip, armature, "rotation", mt, mr)
                channel(clip, armature, "scale", mt, ms)
        else:
            mesh_node = b.node(name=model.name, mesh=mesh_index)
            moved = mesh_node
            if np.any(pivot != 0):
                b.g.nodes[mesh_node].translation = [float(-x) for x in pivot]
                moved = b.node(name=f"{model.name} pivot", children=[mesh_node])
            b.g.scenes[0].nodes.append(moved)
            frames = morph.get(model.name)
            deform = next((c for c in my_clips if getattr(c, "n_vertex_frames", 0)), None)
            if frames is None and deform is not None:
                frames = (deform.frame_times, deform.vertex_frames)
            if frames is not None:
                times, U = np.asarray(frames[0], float), np.asarray(frames[1], float)
                if U.ndim != 3 or U.shape[1:] != V.shape or len(times) != len(U) or len(U) < 1:
                    raise ExportError(f"the deformation frames of {model.name!r} must be (f, n, 3) with "
                                      f"n = {len(V)} and one time per frame.")
                targets, names = [], []
                for f in range(len(U)):
                    targets.append(gl.Attributes(POSITION=b.accessor(
                        (U[f] - V).astype(np.float32), "VEC3", _ARRAY, minmax=True)))
                    names.append(f"frame{f}")
                prim.targets = targets
                mesh.weights = [0.0] * len(U)
                mesh.extras = {"targetNames": names}
                ti = b.accessor(times.astype(np.float32), "SCALAR", minmax=True)
                wi = b.accessor(np.eye(len(U), dtype=np.float32).reshape(-1), "SCALAR")
                sampler = gl.AnimationSampler(input=ti, output=wi, interpolation="LINEAR")
                chan = gl.AnimationChannel(sampler=0, target=gl.AnimationChannelTarget(
                    node=mesh_node, path="weights"))
                if deform is not None and morph.get(model.name) is None:
                    # in the clip's own animation (with its whole-model channels, its loop and fps)
                    samplers, channels, _ = anims.setdefault(deform.name, ([], [], deform))
                    samplers.append(sampler)
                    chan.sampler = len(samplers) - 1
                    channels.append(chan)
                else:
                    b.g.animations.append(gl.Animation(name=f"{model.name} deformation",
                                                       samplers=[sampler], channels=[chan]))
            for clip in my_clips:
                _, _, _, mt, mp, mr, ms = key_arrays(clip)
                channel(clip, moved, "translation", mt, _node_translation(clip, mp, mr, ms, pivot))
                channel(clip, moved, "rotation", mt, mr)
                channel(clip, moved, "scale", mt, ms)
    for name, (samplers, channels, clip) in anims.items():
        b.g.animations.append(gl.Animation(name=name, samplers=samplers, channels=channels,
                                           extras={"loop": bool(clip.loop), "fps": float(clip.fps)}))
    return b.finish()


def export_glb(scene, path, clips=None, morph=None):
    """Write a scene (or one model) as a binary glTF file, atomically.

    A rigged model is bound in its skeleton's rest pose. Its joint nodes stand
    in ``model.pose`` when no written clip has bone keys for it (the pose the
    app's views show, see :func:`still_posed_models`), else in the rest pose,
    the clips' channels moving them.

    Parameters
    ----------
    scene : Scene or Model
    path : str or os.PathLike
        Where to write (``.glb``).
    clips : list of Clip, optional
        Default: ``scene.clips``. A clip is written for a model when its
        ``target`` is the model's name (or empty) and its joints are the
        model's skeleton's.
    morph : dict, optional
        ``{model name: (times (f,), U (f, n, 3))}``: deformation frames of
        models without a skeleton, written as morph targets.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ExportError
        Nothing to export, a clip that does not fit its model, or an
        unwritable place (nothing is written then).
    """
    data = glb_bytes(scene, clips=clips, morph=morph)
    return write_atomic(path, data, ExportError)


# ---------------------------------------------------------------------- reading
def _read_accessor(g, blob, i):
    acc = g.accessors[i]
    bv = g.bufferViews[acc.bufferView]
    ncomp = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}[acc.type]
    dtype = {_FLOAT: np.float32, _UBYTE: np.uint8, _USHORT: np.uint16, _UINT: np.uint32}[
        acc.componentType]
    start = (bv.byteOffset or 0) + (acc.byteOffset or 0)
    arr = np.frombuffer(blob, dtype=dtype, count=acc.count * ncomp, offset=start)
    return arr.reshape(acc.count, ncomp) if ncomp > 1 else arr.copy()


def read_glb(path) -> dict:
    """Read a GLB written by :func:`export_glb` (or any simple skinned glTF).

    Returns
    -------
    dict
        ``gltf`` (the pygltflib document), ``meshes``: list of dicts with
        ``name``, ``V``, ``F``, ``UV``, ``joints``, ``weights``, ``node``,
        ``skin``; ``animations``: ``{name: [(node, path, times, values), ...]}``.
    """
    try:
        g = gl.GLTF2().load_binary(str(path))
    except Exception as exc:  # pygltflib raises many kinds on bad files
        raise ExportError(f"cannot read {path} as GLB ({exc}).") from None
    blob = g.binary_blob()
    meshes = []
    for ni, node in enumerate(g.nodes):
        if node.mesh is None:
            continue
        prim = g.meshes[node.mesh].primitives[0]
        a = prim.attributes
        m = {"name": g.meshes[node.mesh].name, "node": ni, "skin": node.skin,
             "V": _read_accessor(g, blob, a.POSITION).astype(float),
             "F": _read_accessor(g, blob, prim.indices).reshape(-1, 3).astype(np.int64),
             "UV": None, "joints": None, "weights": None, "targets": []}
        if a.TEXCOORD_0 is not None:
            uv = _read_accessor(g, blob, a.TEXCOORD_0).astype(float)
            uv[:, 1] = 1.0 - uv[:, 1]
            m["UV"] = uv
        if a.JOINTS_0 is not None:
            m["joints"] = _read_accessor(g, blob, a.JOINTS_0).astype(np.int64)
            m["weights"] = _read_accessor(g, blob, a.WEIGHTS_0).astype(float)
        for t in prim.targets or []:
            pos = t["POSITION"] if isinstance(t, dict) else t.POSITION
            m["targets"].append(_read_accessor(g, blob, pos).astype(float))
        meshes.append(m)
    anims = {}
    for an in g.animations:
        lst = anims.setdefault(an.name, [])
        for ch in an.channels:
            s = an.samplers[ch.sampler]
            lst.append((ch.target.node, ch.target.path, _read_accessor(g, blob, s.input).astype(float),
                        _read_accessor(g, blob, s.output).astype(float)))
    return {"gltf": g, "blob": blob, "meshes": meshes, "animations": anims}


def _trs(node):
    M = np.eye(4)
    if node.matrix is not None:
        return np.array(node.matrix, float).reshape(4, 4).T
    t = np.array(node.translation or [0, 0, 0], float)
    r = np.array(node.rotation or [0, 0, 0, 1], float)
    s = np.array(node.scale or [1, 1, 1], float)
    M[:3, :3] = Rotation.from_quat(r).as_matrix() * s[None, :]
    M[:3, 3] = t
    return M


def pose_glb(doc, animation=None, t=0.0, mesh=0) -> np.ndarray:
    """Skinned (or morphed) vertices of a mesh of a read GLB at time ``t`` of an animation.

    Evaluates the file as a glTF viewer does: animated node TRS (LINEAR,
    rotations by slerp, held outside the key range), world matrices down the
    node tree, joint matrices ``world(joint) @ inverseBind``, blended by the
    vertex weights; morph weights add target displacements.

    Parameters
    ----------
    doc : dict
        From :func:`read_glb`.
    animation : str, optional
        Its name; None for the rest pose.
    t : float
        Seconds.
    mesh : int
        Index into ``doc['meshes']``.

    Returns
    -------
    (n, 3) float64
    """
    g = doc["gltf"]
    nodes = g.nodes
    local = [_trs(n) for n in nodes]
    parts = {i: {} for i in range(len(nodes))}
    weights = None
    m = doc["meshes"][mesh]
    for node_i, path, times, values in (doc["animations"].get(animation, []) if animation else []):
        if path == "weights":
            k = len(m["targets"])
            weights = sample_keys(times, values.reshape(len(times), k), t, "linear")
            continue
        kind = "slerp" if path == "rotation" else "linear"
        parts[node_i][path] = sample_keys(times, values, t, kind)
    for i, p in parts.items():
        if p:
            n = nodes[i]
            tr = p.get("translation", np.array(n.translation or [0, 0, 0], float))
            r = p.get("rotation", np.array(n.rotation or [0, 0, 0, 1], float))
            s = p.get("scale", np.array(n.scale or [1, 1, 1], float))
            M = np.eye(4)
            M[:3, :3] = Rotation.from_quat(r).as_matrix() * s[None, :]
            M[:3, 3] = tr
            local[i] = M
    parent = {c: i for i, n in enumerate(nodes) for c in (n.children or [])}
    world = {}

    def W(i):
        if i not in world:
            world[i] = local[i] if i not in parent else W(parent[i]) @ local[i]
        return world[i]
    V = m["V"].copy()
    if m["targets"]:
        w = weights if weights is not None else np.array(g.meshes[nodes[m["node"]].mesh].weights or
                                                         [0.0] * len(m["targets"]))
        V = V + np.einsum("f,fnc->nc", w, np.stack(m["targets"]))
    if m["skin"] is None:
        M = W(m["node"])
        return V @ M[:3, :3].T + M[:3, 3]
    skin = g.skins[m["skin"]]
    ibm = _read_accessor(g, doc["blob"], skin.inverseBindMatrices).reshape(-1, 4, 4).transpose(0, 2, 1)
    joint_M = np.stack([W(jn) @ ibm[i] for i, jn in enumerate(skin.joints)])
    Vh = np.concatenate([V, np.ones((len(V), 1))], axis=1)
    blend = np.einsum("nk,nkab->nab", m["weights"], joint_M[m["joints"]])
    return np.einsum("nab,nb->na", blend, Vh)[:, :3]


# ---------------------------------------------------------------- mesh formats
def export_mesh(model, path, posed=True):
    """Write a model's current pose as OBJ, PLY or STL (from the file suffix), atomically.

    Parameters
    ----------
    model : Model
    path : str or os.PathLike
        ``.obj``, ``.ply`` or ``.stl``.
    posed : bool
        Write the skinned vertices of the current pose (else the rest mesh).

    Returns
    -------
    pathlib.Path
    """
    import trimesh
    path = Path(path)
    kind = path.suffix.lower().lstrip(".")
    if kind not in ("obj", "ply", "stl"):
        raise ExportError(f"cannot write {path.suffix or 'files without a suffix'}.",
                          "Use a name ending in .obj, .ply, .stl or .glb.")
    if model is None or model.V is None or model.F is None or not len(model.F):
        raise ExportError("There is no model to export.", "Make a 3D model first.")
    V = model.posed_vertices() if posed and hasattr(model, "posed_vertices") else np.asarray(model.V)
    mesh = trimesh.Trimesh(vertices=np.asarray(V), faces=np.asarray(model.F), process=False)
    if kind == "obj" and model.UV is not None:
        mesh.visual = trimesh.visual.TextureVisuals(uv=np.asarray(model.UV))
        data = trimesh.exchange.obj.export_obj(mesh, include_texture=False, include_normals=True)
    else:
        data = mesh.export(file_type=kind)
    return write_atomic(path, data, ExportError)
