"""A clip as three.js keyframe tracks, and a skinned copy of a rigged model to play them on.

Views that play a clip in the browser (the timeline's 3-D view, the AR photo) give
an ``AnimationMixer`` these tracks: one quaternion track per bone (named by the
skeleton's joint names, as the bones are), the root bone's position, and the
object's own position, quaternion and scale for the whole-model keys (sampled
per frame, so the pivot stays exact). A clip of solved per-vertex frames
(:class:`~creator_nb.model.deform_clip.DeformClip`, ANIMA) becomes morph targets
on the mesh's geometry, one per frame (three r97 takes them as absolute
positions), and one ``NumberKeyframeTrack`` on ``.morphTargetInfluences`` whose
keys are one-hot weights per frame: linear between two frames, as
:meth:`DeformClip.vertices_at <creator_nb.model.deform_clip.DeformClip.vertices_at>`.
The browser receives the frames once and then plays at display rate without the kernel.
"""
from __future__ import annotations

import numpy as np
import pythreejs as p3

__all__ = ["clip_tracks", "skinned_copy", "clip_action", "install_morphs", "morph_tracks", "has_morphs",
           "morph_material"]


def has_morphs(mesh, clip=None) -> bool:
    """Whether ``mesh`` carries morph targets (``clip``'s frames, when given)."""
    key = getattr(mesh, "_creator_morphs", None)
    return key is not None and (clip is None or key == _morph_key(clip))


def _morph_key(clip):
    return (id(clip), clip.n_vertex_frames, clip.vertex_frames.shape[1])


def install_morphs(mesh, clip) -> bool:
    """Put ``clip``'s frames on ``mesh`` as morph targets (once per clip), and let its material morph.

    Parameters
    ----------
    mesh : pythreejs.Mesh
        Showing the clip's model (its ``position`` attribute has the model's vertex count).
    clip : DeformClip

    Returns
    -------
    bool
        False when the mesh does not fit the clip (nothing changed).
    """
    geo = mesh.geometry
    pos = getattr(geo, "attributes", {}).get("position")
    if pos is None or np.asarray(pos.array).shape[0] != clip.vertex_frames.shape[1]:
        return False
    if has_morphs(mesh, clip):
        return True
    frames = tuple(p3.BufferAttribute(np.ascontiguousarray(U, np.float32), normalized=False)
                   for U in clip.vertex_frames)
    morphed = p3.BufferGeometry(index=geo.index, attributes=dict(geo.attributes),
                                morphAttributes={"position": frames})
    with mesh.hold_sync():
        mesh.geometry = morphed
        mesh.morphTargetInfluences = [0.0] * len(frames)   # in place in three (the mixer binds to it)
    morph_material(mesh.material)
    mesh._creator_morphs = _morph_key(clip)
    return True


def morph_material(material) -> None:
    """Let ``material`` draw morph targets: ``morphTargets`` on, and its shader rebuilt.

    three r97 compiles a material's shader once: turning ``morphTargets`` on later is not
    seen until ``needsUpdate`` (pythreejs sends that as a message), so without it the mesh
    keeps its rest shape while the mixer moves the weights (seen in the browser).
    """
    if hasattr(material, "morphTargets"):
        if not material.morphTargets:
            material.morphTargets = True
        material.needsUpdate = True


def morph_tracks(clip) -> list:
    """The ``NumberKeyframeTrack`` that plays a DeformClip's frames: all weights per key.

    One track on ``.morphTargetInfluences`` (the whole array, as three's GLTFLoader plays a
    glTF weights channel): at frame ``j``'s time the weights are one-hot on ``j``, linear
    in between, so two neighbouring frames blend as in ``DeformClip.vertices_at``.
    """
    times, weights = clip.morph_weights()
    return [p3.NumberKeyframeTrack(name=".morphTargetInfluences", times=np.asarray(times, np.float32),
                                   values=np.asarray(weights, np.float32).reshape(-1))]


def clip_tracks(model, clip, bones: bool = True) -> list:
    """Keyframe tracks of ``clip`` for ``model``'s three.js object.

    Parameters
    ----------
    model : Model
    clip : Clip
    bones : bool
        Include the bone tracks (the object is a SkinnedMesh whose bones are
        named as ``model.skeleton``'s joints).
    """
    tracks = []
    if getattr(clip, "n_vertex_frames", 0):
        tracks += morph_tracks(clip)
    times, rots, roots = clip.times, clip.rotations, clip.root_translation
    if clip.n_keys and clip.interpolation != "linear":
        b = clip.bake()
        times, rots, roots = b["times"], b["rotations"], b["root_translation"]
    if clip.n_keys and bones and model.skeleton is not None:
        sk = model.skeleton
        t32 = np.asarray(times, np.float32)
        for j, name in enumerate(sk.names):
            tracks.append(p3.QuaternionKeyframeTrack(
                name=f"{name}.quaternion", times=t32,
                values=np.asarray(rots[:, j], np.float32).reshape(-1)))
        tracks.append(p3.VectorKeyframeTrack(
            name=f"{sk.names[sk.root]}.position", times=t32,
            values=(np.asarray(sk.J[sk.root])[None] + roots).astype(np.float32).reshape(-1)))
    if len(clip.model_times):
        mt = np.arange(clip.n_frames) / clip.fps
        trs = [clip.node_transform(t) for t in mt]
        mt = mt.astype(np.float32)
        for name, i, track in ((".position", 0, p3.VectorKeyframeTrack),
                               (".quaternion", 1, p3.QuaternionKeyframeTrack),
                               (".scale", 2, p3.VectorKeyframeTrack)):
            vals = np.array([x[i] for x in trs], np.float32).reshape(-1)
            tracks.append(track(name=name, times=mt, values=vals))
    return tracks


def skinned_copy(model, material, **kwargs) -> p3.SkinnedMesh:
    """A SkinnedMesh of a rigged model at rest, its bones named as the skeleton's joints (no handles)."""
    from creator_nb.widgets.three import skinned_geometry
    sk = model.skeleton
    J, P = np.asarray(sk.J), np.asarray(sk.P)
    bones = [p3.Bone(name=name, position=tuple(float(v) for v in (J[j] if P[j] < 0 else J[j] - J[P[j]])))
             for j, name in enumerate(sk.names)]
    for j, bone in enumerate(bones):
        bone.children = tuple(bones[c] for c in np.flatnonzero(P == j))
    mesh = p3.SkinnedMesh(skinned_geometry(model), material, children=[bones[sk.root]],
                          frustumCulled=False, **kwargs)
    mesh.skeleton = p3.Skeleton(bones=bones)   # binds with the bones at rest
    return mesh


def clip_action(mesh, model, clip):
    """``(mixer, action)`` playing ``clip`` on ``mesh`` (paused: ``timeScale`` 0), or None without tracks."""
    if getattr(clip, "n_vertex_frames", 0) and not install_morphs(mesh, clip):
        return None
    tracks = clip_tracks(model, clip, bones=isinstance(mesh, p3.SkinnedMesh))
    if not tracks:
        return None
    aclip = p3.AnimationClip(name=clip.name, duration=float(clip.end_time), tracks=tracks)
    mixer = p3.AnimationMixer(rootObject=mesh)
    action = p3.AnimationAction(mixer=mixer, clip=aclip, localRoot=mesh,
                                loop="LoopRepeat" if clip.loop else "LoopOnce",
                                clampWhenFinished=True, timeScale=0.0)
    return mixer, action
