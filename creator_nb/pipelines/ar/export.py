"""Exporting models placed in a photo: a composited PNG, an AR-ready GLB, a model-viewer page.

* :func:`export_png`: the picture of :func:`creator_nb.pictures.ar_render.compose` (photo, shadows,
  models, depth occlusion).
* :func:`glb_bytes` / :func:`export_glb`: the placed models in metres, y up, the plane's frame
  (the plane at ``y = 0``, so an AR viewer's floor placement puts them on the real floor).
  Copies stay instances: one mesh per model, one node per placement referring to it. The
  material is explicit (base colour texture, metallic 0: the default metallic 1 renders dark).
  Models walking their motion paths (:mod:`creator_nb.pipelines.ar.walk`) get a glTF animation ``walk``
  with translation and rotation channels on their placement nodes, so an AR viewer plays it.
  What the AR view shows is written, not the rest shape: a rigged model is skinned, its joints
  in the pose shown at the scene's time, and the scene's playing clip becomes a glTF animation
  of its own (joint and whole-model channels, as :func:`creator_nb.io.gltf.export_glb`).
* :func:`export_model_viewer`: a folder with ``index.html``, the GLB and Google's
  ``model-viewer.min.js`` beside it (the bundle carries three.js; served over HTTP the page
  works offline, with ``ar`` for phones). The bundle is the npm package ``@google/model-viewer``
  (pinned in the repository's ``package.json``, installed by ``npm ci``) or a path you give;
  :func:`find_model_viewer_js` says where it is looked for.
"""
from __future__ import annotations

import html
import os
import shutil
from pathlib import Path

import numpy as np
import pygltflib as gl
from PIL import Image

from creator_nb.constants import FPS
from creator_nb.errors import PhotoARError
from creator_nb.io.atomic import write_atomic


__all__ = ["export_png", "glb_bytes", "export_glb", "export_model_viewer", "find_model_viewer_js", "WALK_ANIMATION",
           "clip_animation_name"]

#: The name of the glTF animation in which placed models walk their paths.
WALK_ANIMATION = "walk"

#: The checkout this package runs from (an editable install), where ``npm ci`` puts node_modules.
_CHECKOUT = Path(__file__).resolve().parents[3]
_MV_REL = Path("node_modules") / "@google" / "model-viewer" / "dist" / "model-viewer.min.js"


def export_png(ar, models, path, *, walk_time=None, **compose_options) -> Path:
    """Write the composited view (see :func:`creator_nb.pictures.ar_render.compose`) as a PNG.

    ``walk_time`` (seconds): the placements that walk (``ar.walks``) are drawn where their walks,
    looping, put them then; None: every model stands where it is placed."""
    from creator_nb.pictures.ar_render import compose
    from creator_nb.pipelines.ar.walk import walking_at

    if walk_time is not None and ar.walks:
        ar = walking_at(ar, float(walk_time))
    img = compose(ar, models, **compose_options)
    path = Path(path)
    Image.fromarray(img).save(path, format="PNG")
    return path


def _walk_keys(clip, fps=FPS, tilt=0.0):
    """Key times ``(k,)``, positions on the plane ``(k, 3)`` (``y = 0``) and rotations about the
    normal ``(k, 4)`` xyzw of a walk clip, as :func:`creator_nb.pipelines.ar.walk.placement_at` poses the
    model: the keys themselves for a linear clip, else the clip sampled at ``fps``."""
    times = np.asarray(clip.model_times, float)
    if len(times) < 2:
        raise PhotoARError(f"The walk {clip.name!r} has no path keys to write.",
                           hint="Draw a path of two or more clicks and press Walk.")
    if clip.interpolation == "linear":
        pos, rot = np.asarray(clip.model_position, float), np.asarray(clip.model_rotation, float)
    else:
        times = np.linspace(times[0], times[-1], max(2, int(np.ceil((times[-1] - times[0]) * fps)) + 1))
        samples = [clip.sample_transform(t) for t in times]
        pos, rot = np.array([s[0] for s in samples]), np.array([s[1] for s in samples])
    pos = pos.copy()
    pos[:, 1] = np.maximum(pos[:, 1], 0.0)  # on the plane, or over it (a path in the air)
    q = np.zeros((len(rot), 4))
    q[:, 1], q[:, 3] = rot[:, 1], rot[:, 3]  # the turn about the plane's normal (placement_at's yaw)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    if tilt:   # a model lying on the plane keeps lying as it turns (placement_at keeps its tilt)
        from creator_nb.model.placement import Placement
        q = np.array([Placement(yaw=float(2 * np.arctan2(r[1], r[3])), tilt=float(tilt)).quaternion() for r in q])
    return times, pos, q


def glb_bytes(ar, models, walks=None, *, clip=None, time=0.0, poses=None, clips=None, more_clips=()) -> bytes:
    """The placed models as a binary glTF (see the module docstring), as the AR view shows them.

    Parameters
    ----------
    ar : ARScene
    models : list of Model
    walks : dict, optional
        ``{placement index: Clip}`` (e.g. :func:`creator_nb.pipelines.ar.walk.walk_clip`); default
        the scene's, ``ar.walks`` (each placement's ``walk``): those placements walk their paths in one glTF animation named ``walk`` (translation and
        rotation channels, LINEAR, on the placement's node), posed at every time as
        :func:`creator_nb.pipelines.ar.walk.placement_at` poses them in the photo.
    clip : Clip, optional
        The scene's playing clip (:func:`creator_nb.pipelines.animate.playback.active_clip`): the models it animates
        get it as a glTF animation of its own name (joint rotations and root translation on their
        skeletons, its whole-model transform on a node above them), as
        :func:`creator_nb.io.gltf.export_glb` writes it. With walks, the ``walk`` animation plays
        it too (sampled at the clip's frame rate), since a viewer plays one animation at a time.
    time : float
        The scene's time (s): the file's still pose is the clip's at this time, as the photo shows.
    poses : list of Pose or None, optional
        One per model: the pose it shows (a pose being edited); default the clip's pose at
        ``time`` for the models it plays on, else ``model.pose``.
    clips : list of (Clip or None), optional
        One per placement: the clip each copy plays (:func:`creator_nb.pipelines.ar.clips.placement_clip`),
        instead of ``clip`` for all. Each clip becomes a glTF animation of its own name with the
        channels of the copies playing it; the ``walk`` animation plays each walking copy's own.
    more_clips : sequence of Clip, optional
        Further clips (e.g. all of ``scene.clips``): each placed model also carries every one of them
        that animates it, as a glTF animation of its own name, so a viewer can pick any of them
        (a model with *jump* and *run* has both). Every animation sets all the channels of the
        models it moves (a clip without whole-model keys holds them where they stand, one without
        bone keys holds the rest pose), so switching animations leaves nothing of the previous one.

    Each placement is a node on the plane (translation = where its base stands, rotation about
    the normal) with a child node scaling and shifting the model so its base is at the parent's
    origin. An unrigged model's mesh hangs there, shared by its copies. A rigged model is
    skinned: each copy has its own joint nodes under that child, posed as shown, and its own
    skinned node (at the scene's root, as glTF wants) of the model's shared mesh.
    """
    from creator_nb.algorithms.rig.skinning import strongest_influences
    from creator_nb.io.gltf import GlbBuilder, add_material, key_arrays

    if not ar.placements:
        raise PhotoARError("No model is placed in the photo.", hint="Click on the plane to place one first.")
    walks = dict(ar.walks if walks is None else walks)
    for i in walks:
        if not (isinstance(i, (int, np.integer)) and 0 <= i < len(ar.placements)):
            raise PhotoARError(f"There is no placed model {i} to walk.", hint="Walk a placed model (its index).")
    if poses is not None and len(poses) != len(models):
        raise PhotoARError(f"{len(poses)} poses were given for {len(models)} models.",
                           hint="Give one pose (or None) per model, in the scene's order.")
    shared = clip
    if clips is None:
        clips = [clip] * len(ar.placements)
    elif len(clips) != len(ar.placements):
        raise PhotoARError(f"{len(clips)} clips were given for {len(ar.placements)} placed models.",
                           hint="Give one clip (or None) per placement, in order.")
    b = GlbBuilder()
    b.g.asset.generator = "creator_nb AR"
    meshes = {}
    samplers, channels = [], []
    by_clip = {}    # id(clip) -> (clip, samplers, channels) of its glTF animation
    in_walk = []    # (node, "bones" | "motion", skeleton, clip) the walk animation also plays the clip on

    for i, p in enumerate(ar.placements):
        clip = clips[i]

        def clip_channel(node, path, times, values, clip):
            if not len(times):
                return
            ti = b.accessor(np.asarray(times, np.float32), "SCALAR", minmax=True)
            vals = np.asarray(values, np.float32)
            _, cs, cc = by_clip.setdefault(id(clip), (clip, [], []))
            cs.append(gl.AnimationSampler(input=ti, output=b.accessor(vals, f"VEC{vals.shape[-1]}"),
                                          interpolation="LINEAR"))
            cc.append(gl.AnimationChannel(sampler=len(cs) - 1, target=gl.AnimationChannelTarget(node=node, path=path)))

        if not 0 <= p.model < len(models):
            raise PhotoARError(f"Placed model {i} refers to model {p.model}, but the scene has {len(models)}.",
                               hint="Remove that placement or add the model back.")
        m = models[p.model]
        V = np.asarray(m.V, float)
        rigged = bool(getattr(m, "is_rigged", False))
        plays = clip is not None and not clip.is_empty and clip.animates(m)
        bones = plays and rigged and clip.n_keys > 0
        moves = plays and len(clip.model_times) > 0
        # the clip it plays, then every other clip of its model (a viewer picks one by name)
        carried = ([clip] if plays else []) + [c for c in dict.fromkeys(more_clips)
                                               if c is not clip and not c.is_empty and c.animates(m)]
        any_moves = any(len(c.model_times) for c in carried)
        any_bones = rigged and any(c.n_keys for c in carried)
        if p.model not in meshes:  # one mesh per model, shared by its copies
            F = np.asarray(m.F)
            attrs = _mesh_attributes(b, V, F, m.UV)
            if rigged:
                J4, W4 = strongest_influences(m.W, dtype=np.float32)
                attrs.JOINTS_0 = b.joints(J4, m.skeleton.k)
                attrs.WEIGHTS_0 = b.accessor(W4, "VEC4", gl.ARRAY_BUFFER)
            prim = gl.Primitive(attributes=attrs, indices=b.indices(F, len(V)),
                                material=add_material(b, m), mode=4)
            b.g.meshes.append(gl.Mesh(name=getattr(m, "name", "") or f"model{p.model}", primitives=[prim]))
            meshes[p.model] = len(b.g.meshes) - 1
        base = p.base_point(V)
        child = b.node(name=f"model {p.model} of placement {i}", translation=[float(x) for x in -p.scale * base],
                       scale=[float(p.scale)] * 3)
        under = child
        if any_moves:   # the clips' whole-model transform, about the origin of the model's frame
            tr, rot, sc = clip.node_transform(time) if moves else ((0.0,) * 3, (0.0, 0.0, 0.0, 1.0), (1.0,) * 3)
            under = b.node(name=f"{clip.name if moves else 'clips'} motion of placement {i}",
                           translation=[float(x) for x in tr], rotation=[float(x) for x in rot],
                           scale=[float(x) for x in sc])
            b.g.nodes[child].children = [under]
            for c in carried:
                end = [0.0, max(float(c.end_time), 1e-3)]
                if len(c.model_times):
                    _, _, _, mt, mp, mr, ms = key_arrays(c)
                    piv = np.asarray(c.pivot, float)
                    from scipy.spatial.transform import Rotation
                    clip_channel(under, "translation", mt, piv + mp - Rotation.from_quat(mr).apply(piv[None] * ms), c)
                    clip_channel(under, "rotation", mt, mr, c)
                    clip_channel(under, "scale", mt, ms, c)
                else:   # a clip that does not move the model puts it back where it stands
                    clip_channel(under, "translation", end, np.zeros((2, 3)), c)
                    clip_channel(under, "rotation", end, np.tile([0.0, 0.0, 0.0, 1.0], (2, 1)), c)
                    clip_channel(under, "scale", end, np.ones((2, 3)), c)
            if moves:
                in_walk.append((under, "motion", None, clip, i))
        if rigged:
            skel = m.skeleton
            pose = poses[p.model] if poses is not None and clip is shared else None  # a copy's own clip: its pose
            if pose is None:
                pose = clip.sample(time) if bones else m.pose
            joints = _joint_nodes(b, skel, pose, f" of placement {i}")
            b.g.nodes[under].children = [joints[skel.root]]
            ibm = np.tile(np.eye(4), (skel.k, 1, 1))
            ibm[:, :3, 3] = -np.asarray(skel.J, float)   # rest joints are unrotated: inverse bind = T(-J)
            ibm_acc = b.accessor(np.transpose(ibm, (0, 2, 1)).reshape(-1, 16).astype(np.float32), "MAT4")
            b.g.skins.append(gl.Skin(name=f"{m.name} of placement {i}", joints=joints,
                                     skeleton=joints[skel.root], inverseBindMatrices=ibm_acc))
            b.g.scenes[0].nodes.append(b.node(name=f"{m.name} of placement {i}", mesh=meshes[p.model],
                                              skin=len(b.g.skins) - 1))
            for c in (carried if any_bones else ()):
                if c.n_keys:
                    times, rots, roots = key_arrays(c)[:3]
                else:   # a clip without bone keys plays the rest pose
                    times = [0.0, max(float(c.end_time), 1e-3)]
                    rots = np.tile([0.0, 0.0, 0.0, 1.0], (2, skel.k, 1))
                    roots = np.zeros((2, 3))
                for j in range(skel.k):
                    clip_channel(joints[j], "rotation", times, np.asarray(rots)[:, j], c)
                clip_channel(joints[skel.root], "translation", times,
                             np.asarray(skel.J, float)[skel.root][None] + roots, c)
            if bones:
                in_walk.append((joints, "bones", skel, clip, i))
        else:
            mesh_node = b.node(name=f"{getattr(m, 'name', '') or 'model'} mesh of placement {i}",
                               mesh=meshes[p.model]) if any_moves else None
            if mesh_node is None:
                b.g.nodes[child].mesh = meshes[p.model]
            else:
                b.g.nodes[under].children = [mesh_node]
        node = b.node(name=f"placement{i}", children=[child], translation=[float(x) for x in p.position],
                      rotation=[float(x) for x in p.quaternion()])
        b.g.scenes[0].nodes.append(node)
        if i in walks:
            times, pos, rot = _walk_keys(walks[i], tilt=p.tilt)
            ti = b.accessor(times.astype(np.float32), "SCALAR", minmax=True)
            for path, values in (("translation", pos), ("rotation", rot)):
                out = b.accessor(values.astype(np.float32), f"VEC{values.shape[1]}")
                samplers.append(gl.AnimationSampler(input=ti, output=out, interpolation="LINEAR"))
                channels.append(gl.AnimationChannel(sampler=len(samplers) - 1,
                                                    target=gl.AnimationChannelTarget(node=node, path=path)))
    if channels and in_walk:
        # a viewer plays one animation at a time: the walk also plays each copy's clip (as the GIF does)
        duration = max(float(w.end_time) for w in walks.values())
        for cid in dict.fromkeys(id(t[3]) for t in in_walk):
            group = [t[:3] for t in in_walk if id(t[3]) == cid]
            _clip_during_walk(b, next(t[3] for t in in_walk if id(t[3]) == cid), duration, group, samplers, channels)
    if channels:
        b.g.animations.append(gl.Animation(name=WALK_ANIMATION, samplers=samplers, channels=channels))
    names = set()
    for clip, cs, cc in by_clip.values():
        name = clip_animation_name(clip)
        while name in names:      # two clips of one name: the animations stay apart
            name += "'"
        names.add(name)
        b.g.animations.append(gl.Animation(name=name, samplers=cs, channels=cc,
                                           extras={"loop": bool(clip.loop), "fps": float(clip.fps)}))
    return b.finish()


def _clip_during_walk(b, clip, duration, targets, samplers, channels):
    """Channels playing ``clip`` (wrapped or held as it plays) on ``targets`` for ``duration``
    seconds, sampled at the clip's frame rate, appended to the walk's ``samplers`` and ``channels``."""
    n = max(2, int(np.ceil(duration * max(float(clip.fps), 1.0))) + 1)
    times = np.linspace(0.0, max(duration, 1e-3), n)
    ti = b.accessor(times.astype(np.float32), "SCALAR", minmax=True)
    poses = moves = None

    def add(node, path, values):
        vals = np.asarray(values, np.float32)
        samplers.append(gl.AnimationSampler(input=ti, output=b.accessor(vals, f"VEC{vals.shape[-1]}"),
                                            interpolation="LINEAR"))
        channels.append(gl.AnimationChannel(sampler=len(samplers) - 1,
                                            target=gl.AnimationChannelTarget(node=node, path=path)))
    for node, kind, skel in targets:
        if kind == "motion":
            moves = moves or [clip.node_transform(t) for t in times]
            for k, path in enumerate(("translation", "rotation", "scale")):
                add(node, path, np.array([m[k] for m in moves]))
        else:
            poses = poses or [clip.sample(t) for t in times]
            R = np.stack([q.rotations for q in poses])
            for j in range(skel.k):
                add(node[j], "rotation", R[:, j])
            add(node[skel.root], "translation", np.asarray(skel.J, float)[skel.root][None]
                + np.stack([q.root_translation for q in poses]))


def clip_animation_name(clip) -> str:
    """The name of the glTF animation :func:`glb_bytes` writes ``clip`` as (never ``walk``)."""
    return clip.name if clip.name and clip.name != WALK_ANIMATION else f"{clip.name or 'clip'} (clip)"


def _joint_nodes(b, skel, pose, suffix):
    """One node per joint of ``skel`` in the hierarchy ``skel.P``, posed by ``pose`` (None: rest):
    translation to the parent (the root's: its rest place plus the root translation), rotation the
    joint's local rotation."""
    J, P = np.asarray(skel.J, float), np.asarray(skel.P)
    R = None if pose is None or pose.rotations is None else np.asarray(pose.rotations, float)
    root_t = np.zeros(3) if pose is None or pose.root_translation is None else np.asarray(pose.root_translation, float)
    nodes = []
    for j in range(skel.k):
        rel = J[j] + root_t if P[j] < 0 else J[j] - J[P[j]]
        kw = {} if R is None else {"rotation": [float(x) for x in R[j]]}
        nodes.append(b.node(name=f"{skel.names[j]}{suffix}", translation=[float(x) for x in rel], **kw))
    for j in range(skel.k):
        kids = [nodes[c] for c in np.flatnonzero(P == j)]
        if kids:
            b.g.nodes[nodes[j]].children = kids
    return nodes


def _mesh_attributes(b, V, F, UV):
    """Positions (with min/max), normals and texture coordinates (V flipped: glTF's origin is the
    top left) of one mesh, as accessors of builder ``b``."""
    from creator_nb.io.gltf import unit_normals as normals

    target = gl.ARRAY_BUFFER

    attrs = gl.Attributes(POSITION=b.accessor(V.astype(np.float32), "VEC3", target, minmax=True),
                          NORMAL=b.accessor(normals(V, F), "VEC3", target))
    if UV is not None and len(UV) == len(V):
        uv = np.asarray(UV, float).copy()
        uv[:, 1] = 1.0 - uv[:, 1]
        attrs.TEXCOORD_0 = b.accessor(uv.astype(np.float32), "VEC2", target)
    return attrs


def export_glb(ar, models, path, walks=None, **shown) -> Path:
    """Write :func:`glb_bytes` to ``path`` (atomically: a refused export leaves an old file as it was).

    ``shown``: ``clip``, ``time`` and ``poses`` of :func:`glb_bytes` (what the AR view shows)."""
    return write_atomic(path, glb_bytes(ar, models, walks, **shown), PhotoARError)


def find_model_viewer_js(extra=()) -> Path | None:
    """``model-viewer.min.js`` from ``extra`` paths, ``$MODEL_VIEWER_JS``, or an npm install in the
    current folder or its parents, in the checkout this package runs from (``npm ci`` there), or
    in the home folder; None when there is none."""
    cands = [Path(p) for p in extra]
    if os.environ.get("MODEL_VIEWER_JS"):
        cands.append(Path(os.environ["MODEL_VIEWER_JS"]))
    here = Path.cwd()
    cands += [d / _MV_REL for d in (here, *here.parents)] + [_CHECKOUT / _MV_REL, Path.home() / _MV_REL]
    for c in cands:
        if c.is_file():
            return c
    return None


_PAGE = """<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<script type="module" src="model-viewer.min.js"></script>
<style>
  html, body {{ margin: 0; height: 100%; background: #f6f5ef; font-family: sans-serif; }}
  model-viewer {{ width: 100%; height: 90vh; }}
  p {{ margin: 0.5em 1em; color: #444; }}
</style>
</head>
<body>
<model-viewer src="{glb}" alt="{title}" camera-controls touch-action="pan-y" shadow-intensity="1"{anim}
  ar ar-modes="webxr scene-viewer quick-look" ar-placement="floor" poster="{poster}"></model-viewer>
{picker}<p>{title}: {n} placed model(s) in metres{walking}. Serve this folder over HTTP (for example
<code>python -m http.server</code>) and open it; on a phone, the AR button puts them on your floor.</p>
{picker_js}</body>
</html>
"""

#: The page's clip menu (when the GLB has several animations): model-viewer's ``animation-name``.
_PICKER = """<p><label>Animation: <select id="animation" class="creator-animation">{options}</select></label></p>
"""
_PICKER_JS = """<script>
  const viewer = document.querySelector('model-viewer');
  document.getElementById('animation').addEventListener('change', (e) => {{
    if (!e.target.value) {{ viewer.pause(); viewer.currentTime = 0; return; }}
    viewer.animationName = e.target.value;
    viewer.currentTime = 0;
    viewer.play();
  }});
</script>
"""


def export_model_viewer(ar, models, folder, *, title="creator_nb scene", model_viewer_js=None,
                        poster=True, walks=None, clip=None, time=0.0, poses=None, clips=None,
                        instance_shapes=None, more_clips=()) -> Path:
    """Write a page that shows the placed models with Google's model-viewer, offline.

    Parameters
    ----------
    ar : ARScene
    models : list of Model
    folder : path
        Created if needed; receives ``index.html``, ``scene.glb``, ``model-viewer.min.js`` and,
        with ``poster``, ``poster.png`` (the composited photo view).
    model_viewer_js : path, optional
        The bundle to copy (default: :func:`find_model_viewer_js`).
    walks : dict, optional
        ``{placement index: Clip}``: those models walk their paths, looping (see :func:`glb_bytes`);
        default the scene's (``ar.walks``).
    clip, time, poses, clips, more_clips
        The playing clip, the scene's time, the poses shown, each copy's clip and the other clips
        the GLB carries (see :func:`glb_bytes`); the page plays the walk when there is one, else
        the clip, and with several animations offers a menu of them (model-viewer's
        ``animation-name``), so each clip of a model (jump, run, ...) can be watched.

    Raises
    ------
    PhotoARError
        No bundle is found (a page fetching it from the internet would not work offline).
    """
    js = Path(model_viewer_js) if model_viewer_js is not None else find_model_viewer_js()
    if js is None or not js.is_file():
        raise PhotoARError("model-viewer.min.js was not found, so the page could not work offline.",
                           hint="Run `npm install @google/model-viewer` here, or pass model_viewer_js= its path "
                                "(node_modules/@google/model-viewer/dist/model-viewer.min.js).")
    walks = dict(ar.walks if walks is None else walks)
    data = glb_bytes(ar, models, walks, clip=clip, time=time, poses=poses, clips=clips,
                     more_clips=more_clips)  # refusals first
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    write_atomic(folder / "scene.glb", data, PhotoARError)
    shutil.copyfile(js, folder / "model-viewer.min.js")
    poster_name = ""
    if poster and ar.plane is not None:
        try:
            from creator_nb.pipelines.animate.playback import vertices_at
            shapes = [vertices_at(m, clip if clip is not None and not clip.is_empty and clip.animates(m) else None,
                                  time, pose=None if poses is None else poses[k]) for k, m in enumerate(models)]
            export_png(ar, models, folder / "poster.png", shapes=shapes, instance_shapes=instance_shapes)
            poster_name = "poster.png"
        except PhotoARError:
            poster_name = ""
    names = [a.name for a in gl.GLTF2.load_from_bytes(data).animations]
    played = WALK_ANIMATION if walks else None
    if played is None and clip is not None:
        name = clip_animation_name(clip)
        played = name if name in names else None
    anim = f' autoplay animation-name="{html.escape(played)}"' if played else ""
    if played is None and names:     # still until one is picked from the menu
        anim = f' animation-name="{html.escape(names[0])}"'
        names = ["", *names]
    picker = picker_js = ""
    if len(names) > 1:
        options = "".join(f'<option value="{html.escape(n)}"{" selected" if n == played else ""}>'
                          f'{html.escape(n) if n else "(still)"}</option>' for n in names)
        picker, picker_js = _PICKER.format(options=options), _PICKER_JS.format()
    walking = f", {len(walks)} of them walking their paths" if walks else ""
    page = _PAGE.format(title=html.escape(title), glb="scene.glb", poster=poster_name, n=len(ar.placements),
                        anim=anim, walking=walking, picker=picker, picker_js=picker_js)
    (folder / "index.html").write_text(page, encoding="utf-8")
    return folder / "index.html"
