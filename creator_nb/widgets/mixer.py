"""A clip as three.js keyframe tracks, and a skinned copy of a rigged model to play them on.

Views that play a clip in the browser (the timeline's 3-D view, the AR photo) give
an ``AnimationMixer`` these tracks: one quaternion track per bone (named by the
skeleton's joint names, as the bones are), the root bone's position, and the
object's own position, quaternion and scale for the whole-model keys (sampled
per frame, so the pivot stays exact).
"""
from __future__ import annotations

import numpy as np
import pythreejs as p3

__all__ = ["clip_tracks", "skinned_copy", "clip_action"]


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
    from creator_nb.widgets.rig_view import skinned_geometry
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
    tracks = clip_tracks(model, clip, bones=isinstance(mesh, p3.SkinnedMesh))
    if not tracks:
        return None
    aclip = p3.AnimationClip(name=clip.name, duration=float(clip.end_time), tracks=tracks)
    mixer = p3.AnimationMixer(rootObject=mesh)
    action = p3.AnimationAction(mixer=mixer, clip=aclip, localRoot=mesh,
                                loop="LoopRepeat" if clip.loop else "LoopOnce",
                                clampWhenFinished=True, timeScale=0.0)
    return mixer, action
