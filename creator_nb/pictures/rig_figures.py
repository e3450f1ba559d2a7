"""Pictures of rigs for notebooks: posed models with their bones, weights, sphere meshes.

Models are drawn with :func:`creator_nb.pictures.render.render_models` (the viewport's
camera and lights); joints and bones are drawn over them, always visible, as
the viewport shows them. Joint colours follow CREATOR's kinds.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from creator_nb.algorithms.rig.skinning import dqs, forward_kinematics, lbs

__all__ = ["project", "posed", "show_rig", "show_spheres", "show_skeleton_2d", "KIND_COLORS"]

#: Joint colours by kind (root fixed, parent rotates, child translates and rotates).
KIND_COLORS = {"root": "#d62728", "parent": "#1f77b4", "child": "#2ca02c"}


def project(camera, X, width, height):
    """(n, 2) pixel positions of world points in a picture made with ``camera``."""
    M = camera.view_matrix()
    Xc = np.asarray(X, float) @ M[:3, :3].T + M[:3, 3]
    w = np.maximum(-Xc[:, 2], 1e-12)
    f = 1.0 / np.tan(np.radians(camera.fov) / 2)
    aspect = width / height
    x = (Xc[:, 0] / w * (f / aspect) + 1.0) * 0.5 * width
    y = (1.0 - Xc[:, 1] / w * f) * 0.5 * height
    return np.column_stack([x, y])


def posed(model, skeleton=None, pose=None, method="lbs"):
    """Posed vertices and joint positions.

    Returns
    -------
    U : (n, 3) float64
    Jp : (k, 3) float64
    """
    skeleton = skeleton if skeleton is not None else model.skeleton
    pose = pose if pose is not None else getattr(model, "pose", None)
    k = skeleton.k
    q = np.tile([0.0, 0, 0, 1], (k, 1)) if pose is None else pose.rotations
    tr = None if pose is None else pose.root_translation
    R, t = forward_kinematics(skeleton.J, skeleton.P, q, tr)
    U = (dqs if method == "dqs" else lbs)(model.V, model.W, R, t)
    Jp = np.einsum("kij,kj->ki", R, skeleton.J) + t
    return U, Jp


def _view(models_like, V_all, camera, width, height):
    from creator_nb.pictures.view_setup import DEFAULT_CAMERA

    if camera is None:
        camera = DEFAULT_CAMERA.fit(np.asarray(V_all), aspect=width / height)
    return camera


def _draw_bones(ax, xy, P, kinds=None, names=None, size=30, label=False, color="#222222"):
    for j, p in enumerate(P):
        if p >= 0:
            ax.plot(xy[[p, j], 0], xy[[p, j], 1], "-", color="white", lw=4, alpha=0.9, zorder=3)
            ax.plot(xy[[p, j], 0], xy[[p, j], 1], "-", color=color, lw=2, zorder=4)
    cols = [KIND_COLORS.get(k, "#444444") for k in (kinds or ["parent"] * len(P))]
    ax.scatter(xy[:, 0], xy[:, 1], s=size, c=cols, edgecolors="white", linewidths=1.2, zorder=5)
    if label and names is not None:
        for (x, y), n in zip(xy, names):
            ax.annotate(n, (x, y), xytext=(4, -4), textcoords="offset points", fontsize=7, zorder=6)


def show_rig(model, skeleton=None, pose=None, *, method="lbs", joint=None, ax=None, camera=None,
             width=360, height=360, title=None, labels=False, bones=True, extra_joints=None):
    """Draw a (posed) model with its skeleton over it.

    Parameters
    ----------
    model : Model
        With ``V``, ``F``, ``W`` (and a texture for colour).
    skeleton, pose : optional
        Default: the model's own.
    method : {"lbs", "dqs"}
    joint : int or str, optional
        Colour the model by this joint's weights (MagicToon Fig. 8) instead of its texture.
    extra_joints : (m, 3) array, optional
        More points to draw (e.g. the placed joints), as black crosses.
    """
    import matplotlib.pyplot as plt

    from creator_nb.pictures.render import render_models

    skeleton = skeleton if skeleton is not None else model.skeleton
    if pose is None and getattr(model, "pose", None) is None or model.W is None:
        U, Jp = np.asarray(model.V), np.asarray(skeleton.J)
    else:
        U, Jp = posed(model, skeleton, pose, method)
    shown = SimpleNamespace(V=U, F=model.F, UV=getattr(model, "UV", None),
                            texture=getattr(model, "texture", None), meta=dict(getattr(model, "meta", {}) or {}))
    camera = _view(shown, np.vstack([U, Jp]), camera, width, height)
    kw = {}
    if joint is not None:
        j = skeleton.index(joint) if isinstance(joint, str) else int(joint)
        kw = dict(vertex_colors=np.asarray(model.W)[:, j], cmap="viridis", vmin=0.0, vmax=1.0)
    img = render_models([shown], width=width, height=height, camera=camera, **kw)
    if ax is None:
        _, ax = plt.subplots(figsize=(width / 90, height / 90))
    ax.imshow(img)
    if bones:
        _draw_bones(ax, project(camera, Jp, width, height), skeleton.P, skeleton.kinds, skeleton.names,
                    label=labels)
    if extra_joints is not None:
        xy = project(camera, np.asarray(extra_joints, float), width, height)
        ax.scatter(xy[:, 0], xy[:, 1], marker="x", c="k", s=40, zorder=6)
    return _frame(ax, width, height, title)


def _frame(ax, width, height, title):
    """Pixel limits (y down), no axes, the title: how every picture here is framed."""
    ax.set_xlim(0, width)
    ax.set_ylim(height, 0)
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def show_spheres(model, sphere_mesh, skeleton=None, *, ax=None, camera=None, width=360, height=360, title=None):
    """The model with its sphere mesh (circles and links) and optionally the skeleton made from it."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle

    from creator_nb.pictures.render import render_models

    camera = _view(model, model.V, camera, width, height)
    img = render_models([model], width=width, height=height, camera=camera)
    if ax is None:
        _, ax = plt.subplots(figsize=(width / 90, height / 90))
    ax.imshow(img, alpha=0.55)
    xy = project(camera, sphere_mesh.centers, width, height)
    # projected radius: a point one radius away along the camera's x axis
    M = camera.view_matrix()
    side = M[0, :3]
    rim = project(camera, sphere_mesh.centers + sphere_mesh.radii[:, None] * side, width, height)
    rpx = np.linalg.norm(rim - xy, axis=1)
    for a, b in sphere_mesh.edges:
        ax.plot(xy[[a, b], 0], xy[[a, b], 1], "-", color="#888888", lw=0.8, zorder=2)
    for i, ((x, y), r) in enumerate(zip(xy, rpx)):
        ax.add_patch(Circle((x, y), max(r, 2), fill=True, fc="#ff7f0e33", ec="#ff7f0e", lw=1, zorder=3))
        ax.annotate(str(i), (x, y), ha="center", va="center", fontsize=6, zorder=6)
    if skeleton is not None:
        _draw_bones(ax, project(camera, skeleton.J, width, height), skeleton.P, skeleton.kinds)
    return _frame(ax, width, height, title)


def show_skeleton_2d(image, skeleton, *, ax=None, title=None, labels=False, placed=None, color="#222222"):
    """A pixel-frame skeleton over its picture (x right, y down)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(4, 4))
    if image is not None:
        ax.imshow(image, cmap="gray" if np.ndim(image) == 2 else None)
    _draw_bones(ax, np.asarray(skeleton.J)[:, :2], skeleton.P, skeleton.kinds, skeleton.names,
                label=labels, color=color)
    if placed is not None:
        P = np.array([np.asarray(v, float)[:2] for v in placed.values()])
        ax.scatter(P[:, 0], P[:, 1], marker="s", s=50, facecolors="none", edgecolors="k", zorder=6)
    ax.set_axis_off()
    if title:
        ax.set_title(title, fontsize=9)
    return ax
