"""End-to-end: drag a joint of a rigged model in headless Chromium; the model's pixels move.

What only a browser proves: the SkinnedMesh is bound and skinned on the GPU (three r97),
the joint spheres are pickable through the model, a real mouse drag in the viewport's edit
mode reaches the kernel as a pose (``model.pose`` and the bones' quaternions), and the
bone quaternions that come back move the drawn mesh; undo moves it back.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest

from .conftest import NotebookRun, changed_fraction, notebook_session, screenshot, on_screen, wait_until

pytestmark = pytest.mark.e2e

NOTEBOOK = "app.ipynb"

#: Kernel code: rig the app's model with a vertical three-joint chain and bone-heat weights,
#: and project world points to the viewport's normalised device coordinates.
RIG_SETUP = """
import numpy as _np
from scipy.spatial.transform import Rotation as _Rot
from creator_nb.algorithms.rig.bone_heat import bone_heat as _bone_heat
from creator_nb.model.skeleton import Skeleton as _Sk, Pose as _Pose
from creator_nb.pipelines.rig.posing import joint_positions as _jp
_m = app.scene.models[0]
_lo, _hi = _m.V.min(0), _m.V.max(0)
_c, _h = (_lo + _hi) / 2, (_hi - _lo)[1]
_J = _np.array([[_c[0], _lo[1] + 0.25 * _h, 0.0], [_c[0], _c[1], 0.0], [_c[0], _hi[1] - 0.2 * _h, 0.0]])
_sk = _Sk(_J, [-1, 0, 1], names=["base", "middle", "top"])
_W = _bone_heat(_m.V, _m.F, _sk.J, _sk.P)
with _m.hold_trait_notifications():
    _m.skeleton, _m.W, _m.pose = _sk, _W, _Pose.identity(_sk)

def _ndc(p):
    c = app.viewport.camera
    R = _Rot.from_quat(c.quaternion).as_matrix()
    q = R.T @ (_np.asarray(p, float) - _np.asarray(c.position, float))
    t = _np.tan(_np.radians(c.fov / 2))
    return [float(q[0] / (-q[2] * t * c.aspect)), float(q[1] / (-q[2] * t))]

def _joint_ndc(j):
    return _ndc(_jp(_m.skeleton, _m.pose)[j])
"""


@pytest.fixture(scope="module")
def rig_run(browser: Any, lab_server: Any) -> Iterator[NotebookRun]:
    """The app notebook run in a page, its model rigged from the kernel."""
    with notebook_session(browser, lab_server, NOTEBOOK, setup=RIG_SETUP,
                          ready="type(app.viewport.mesh_of(_m)).__name__ == 'SkinnedMesh'",
                          scroll_to=".creator-viewport canvas") as run:
        yield run


def _page_xy(box: dict, ndc) -> tuple[float, float]:
    return box["x"] + (ndc[0] + 1) / 2 * box["width"], box["y"] + (1 - ndc[1]) / 2 * box["height"]


def _until_moves_arrive(page: Any, kernel: Any, x: float, y: float, timeout: float = 20) -> None:
    """Nudge the mouse by a pixel until the kernel hears a drag move.

    The drag plane appears in the page only after the press went to the kernel and the
    plane's update came back; on a loaded machine that takes a while, and moves before it
    hit nothing.
    """
    t_end = time.monotonic() + timeout
    i = 0
    while time.monotonic() < t_end:
        i += 1
        page.mouse.move(x + (i % 2), y)
        page.wait_for_timeout(100)
        if kernel.eval("app.viewport.rig.controller_of(_m).n_moves") > 0:
            return
    raise TimeoutError("no drag move reached the kernel")


def test_drag_a_joint_and_the_model_moves(rig_run: NotebookRun, screenshot_dir: Path) -> None:
    page, kernel = rig_run.page, rig_run.kernel
    canvas = ".creator-viewport canvas"
    page.wait_for_timeout(1500)   # the skinned mesh, bones and joint spheres reach the browser
    before = screenshot(page, canvas, screenshot_dir / "rig-before.png")
    assert before.reshape(-1, 3).std(axis=0).max() > 5, "the viewport is blank"

    # edit mode through the viewport's own toggle
    toggle = on_screen(page, ".creator-viewport-mode")
    toggle.wait_for(state="visible", timeout=20_000)
    toggle.get_by_text("edit", exact=True).click()
    wait_until(lambda: kernel.eval("app.viewport.mode.value == 'edit'"), 20, 0.2, "edit mode")

    box = on_screen(page, canvas).bounding_box()
    x0, y0 = _page_xy(box, kernel.eval("_joint_ndc(2)"))
    page.mouse.move(x0, y0)
    page.mouse.down()
    # the kernel hears the press and raises the drag plane before the moves count
    wait_until(lambda: kernel.eval("app.viewport.rig.controller_of(_m).active == 2"), 20, 0.1,
               "the press on the top joint")
    _until_moves_arrive(page, kernel, x0, y0)
    dx = 0.3 * box["width"]
    for i in range(1, 16):
        page.mouse.move(x0 + dx * i / 15, y0 + 0.05 * box["height"] * i / 15)
        page.wait_for_timeout(40)
    page.mouse.up()
    wait_until(lambda: kernel.eval("app.viewport.rig.controller_of(_m).active is None"), 20, 0.1,
               "the release")
    # the pose reached the kernel, and the bones carry it
    assert not kernel.eval("_m.pose.is_identity()")
    moves = kernel.eval("app.viewport.rig.controller_of(_m).n_moves")
    assert moves >= 3, f"only {moves} drag moves reached the kernel"
    # (the browser echoes every bone update back; older echoes may still be on their way)
    wait_until(lambda: kernel.eval(
        "bool(_np.allclose([list(b.quaternion) for b in app.viewport.rig.bones_of(_m)], _m.pose.rotations,"
        " atol=1e-9))"), 20, 0.2, "the bones to carry the pose")
    # the top joint went right on the screen, towards the mouse
    x1, _ = _page_xy(box, kernel.eval("_joint_ndc(2)"))
    assert x1 - x0 > 0.3 * dx, f"the joint moved {x1 - x0:.0f} px for a {dx:.0f} px drag"
    assert kernel.eval("_m.can_undo_pose")

    shots = {}

    def moved() -> bool:
        shots["after"] = screenshot(page, canvas, screenshot_dir / "rig-after.png")
        return changed_fraction(before, shots["after"]) > 0.01

    wait_until(moved, 30, 0.3, "the posed model to be drawn")
    frac = changed_fraction(before, shots["after"])
    print(f"\nscreenshots in {screenshot_dir}; {moves} moves; {frac:.1%} of the viewport changed")

    # a re-bind (what a page connecting later gets) binds at rest and poses again: same picture
    kernel.run("app.viewport.rig.rebind()")
    page.wait_for_timeout(1500)
    rebound = screenshot(page, canvas, screenshot_dir / "rig-rebound.png")
    assert changed_fraction(shots["after"], rebound) < 0.1 * frac, "the re-bound mesh is drawn differently"

    # a posed model shown afresh (a scene file opened, say) binds at rest and shows the pose
    kernel.run("app.scene.set_models([])")
    page.wait_for_timeout(800)
    kernel.run("app.scene.set_models([_m])")
    wait_until(lambda: changed_fraction(shots["after"], screenshot(page, canvas, screenshot_dir / "rig-reshown.png"))
               < 0.1 * frac, 30, 0.3, "the posed model to be shown again as it was")

    # undo goes back to the rest pose in the kernel and on the screen
    kernel.run("app.viewport.mode.value = 'orbit'; app.viewport.rig.undo()")
    assert kernel.eval("_m.pose.is_identity()")

    def back() -> bool:
        shots["undo"] = screenshot(page, canvas, screenshot_dir / "rig-undo.png")
        return changed_fraction(before, shots["undo"]) < 0.25 * frac

    wait_until(back, 30, 0.3, "the rest pose to be drawn again")
    rig_run.errors.check()
    tracebacks = kernel.errors()
    assert not tracebacks, "kernel raised:\n" + "\n\n".join(tracebacks)


#: Where a person clicks on the bear for the nine template joints (fractions of its half-extent).
BEAR_CLICKS = {
    "head": (0.0, 0.75), "neck": (0.0, 0.35), "pelvis": (0.0, -0.35),
    "left_shoulder": (0.4, 0.2), "right_shoulder": (-0.4, 0.2),
    "left_hand": (0.8, -0.1), "right_hand": (-0.8, -0.1),
    "left_foot": (0.45, -0.85), "right_foot": (-0.45, -0.85),
}


def test_rig_step_in_the_browser(rig_run: NotebookRun, screenshot_dir: Path) -> None:
    """The Rig tab: click the nine template joints on the model, press Rig, drag a hand."""
    page, kernel = rig_run.page, rig_run.kernel
    canvas = ".creator-viewport canvas"
    kernel.run("with _m.hold_trait_notifications():\n    _m.skeleton, _m.pose, _m.W = None, None, None\n"
               "app.viewport.mode.value = 'orbit'")
    wait_until(lambda: kernel.eval("type(app.viewport.mesh_of(_m)).__name__ == 'Mesh'"), 20, 0.2, "unrigged")
    page.get_by_text("Rig", exact=True).filter(visible=True).first.click()
    wait_until(lambda: kernel.eval("app.rig_panel.placing.value and app.viewport.mode.value == 'edit'"),
               20, 0.2, "placing in edit mode")
    page.wait_for_timeout(800)
    box = on_screen(page, canvas).bounding_box()
    for name, (fx, fy) in BEAR_CLICKS.items():
        ndc = kernel.eval(f"_ndc([(_lo[0] + _hi[0]) / 2 + {fx} * (_hi[0] - _lo[0]) / 2, "
                          f"(_lo[1] + _hi[1]) / 2 + {fy} * (_hi[1] - _lo[1]) / 2, (_lo[2] + _hi[2]) / 2])")  # mid-plane: the ray meets the front inside the outline
        page.mouse.click(*_page_xy(box, ndc))
        wait_until(lambda name=name: kernel.eval(f"{name!r} in app.rig_panel.placed"), 20, 0.1, f"{name} placed")
    page.wait_for_timeout(500)
    screenshot(page, canvas, screenshot_dir / "rig-step-placed.png")
    on_screen(page, ".creator-rig").click()
    wait_until(lambda: kernel.eval("_m.is_rigged and type(app.viewport.mesh_of(_m)).__name__ == 'SkinnedMesh'"),
               120, 0.3, "the model to be rigged")
    assert kernel.eval("_m.skeleton.k") == 18
    status = kernel.eval("app.status")
    assert "Rigged" in status, status
    page.wait_for_timeout(1500)
    before = screenshot(page, canvas, screenshot_dir / "rig-step-rigged.png")
    j = kernel.eval("_m.skeleton.index('left_hand')")
    x0, y0 = _page_xy(box, kernel.eval(f"_joint_ndc({j})"))
    page.mouse.move(x0, y0)
    page.mouse.down()
    wait_until(lambda: kernel.eval(f"app.viewport.rig.controller_of(_m).active == {j}"), 20, 0.1, "the press")
    _until_moves_arrive(page, kernel, x0, y0)
    for i in range(1, 11):
        page.mouse.move(x0 - 0.02 * box["width"] * i, y0 - 0.035 * box["height"] * i)
        page.wait_for_timeout(40)
    page.mouse.up()
    wait_until(lambda: kernel.eval("app.viewport.rig.controller_of(_m).active is None"), 20, 0.1, "the release")
    assert not kernel.eval("_m.pose.is_identity()")
    # the shoulder stayed where it was; the hand went up towards the mouse
    x1, y1 = _page_xy(box, kernel.eval(f"_joint_ndc({j})"))
    assert y0 - y1 > 0.1 * box["height"], f"the hand moved up {y0 - y1:.0f} px"
    wait_until(lambda: changed_fraction(before, screenshot(page, canvas, screenshot_dir / "rig-step-posed.png"))
               > 0.005, 30, 0.3, "the posed arm to be drawn")
    posed = screenshot(page, canvas)
    # the weights of the dragged hand's bone as colours (MagicToon Fig. 8), still posed
    kernel.run("app.viewport.rig.display.value = 'weights'")
    wait_until(lambda: changed_fraction(posed, screenshot(page, canvas, screenshot_dir / "rig-step-weights.png"))
               > 0.05, 30, 0.3, "the weights colours")
    kernel.run("app.viewport.rig.display.value = 'texture'")
    rig_run.errors.check()
    tracebacks = kernel.errors()
    assert not tracebacks, "kernel raised:\n" + "\n\n".join(tracebacks)


#: Kernel code: rig the app's model from its sphere mesh (chains from the middle sphere out to each
#: extremity), and the pointer's ray through a pixel of the viewport (normalised device coordinates).
SPHERE_RIG = """
from creator_nb.algorithms.rig.sqem import sphere_chains as _chains
from creator_nb.pipelines.rig.rigging import auto_spheres as _auto, chains_to_skeleton as _c2s, rig_model as _rig
from creator_nb.pipelines.rig.posing import fixed_joints as _fixed
import warnings as _warnings
app.viewport.mode.value = 'orbit'
_sm = _auto(_m, 10)
_ctr = int(_np.argmin(_np.linalg.norm(_sm.centers - _m.V.mean(0), axis=1)))
with _warnings.catch_warnings():
    _warnings.simplefilter('ignore')
    _rig(_m, _c2s(_sm, _chains(_sm, _ctr)))
_sk = _m.skeleton
_P = _np.asarray(_sk.P)
_size = float(_np.ptp(_m.V, axis=0).max())

def _subtree(j):
    inside = _np.zeros(_sk.k, bool); inside[j] = True
    for _ in range(_sk.k):
        inside |= (_P >= 0) & inside[_np.maximum(_P, 0)]
    return inside

def _ray(ndc):
    c = app.viewport.camera
    R = _Rot.from_quat(c.quaternion).as_matrix()
    t = _np.tan(_np.radians(c.fov / 2))
    d = R @ _np.array([ndc[0] * t * c.aspect, ndc[1] * t, -1.0])
    return _np.asarray(c.position, float), d / _np.linalg.norm(d)

def _ray_gap(ndc, j):
    o, d = _ray(ndc)
    w = _jp(_sk, _m.pose)[j] - o
    return float(_np.linalg.norm(w - (w @ d) * d) / _size)

# the limb reaching furthest sideways, and its first sphere joint
_hangs = _np.flatnonzero(_fixed(_sk) & (_P >= 0))
_hang = max(_hangs, key=lambda h: abs(_sk.J[_np.flatnonzero(_P == h)[0], 0] - _sk.J[_sk.root, 0]))
_first = int(_np.flatnonzero(_P == _hang)[0])

def _path_ndc(n=12):
    # the pointer goes round the limb's root on the screen, over points the joint can reach
    c = app.viewport.camera
    R = _Rot.from_quat(c.quaternion).as_matrix()
    X = _jp(_sk, _m.pose)
    b = X[_first] - X[_hang]
    L = float(_np.linalg.norm(b))
    a0 = _np.arctan2(b @ R[:, 1], b @ R[:, 0])
    turn = _np.sign(b @ R[:, 0]) or 1.0
    return [_ndc(X[_hang] + 0.9 * L * (_np.cos(a0 + turn * s) * R[:, 0] + _np.sin(a0 + turn * s) * R[:, 1]))
            for s in _np.linspace(0.08, 1.0, n)]
"""

#: Kernel code after the drag: how far the vertices of the body's other limbs moved (fractions of the size).
OTHER_LIMBS = """
_Vp = _m.posed_vertices('lbs')
_moved = _np.linalg.norm(_Vp - _V_before, axis=1) / _size
_apart = _np.zeros(_sk.k, bool)
for _h in _hangs:
    if not (_subtree(_h) & _subtree(_hang)).any():
        _apart |= _subtree(_h)
_others = _apart[_m.W.argmax(axis=1)]
_mine = _subtree(_hang)[_m.W.argmax(axis=1)]
"""


def test_a_sphere_rig_limb_follows_a_real_mouse_and_moves_alone(rig_run: NotebookRun, screenshot_dir: Path) -> None:
    """CREATOR's sphere rig: a real mouse drags a limb's first joint in edit mode; at the end the
    joint is under the pointer, and the other limbs' vertices have not moved."""
    page, kernel = rig_run.page, rig_run.kernel
    canvas = ".creator-viewport canvas"
    kernel.run(SPHERE_RIG)
    wait_until(lambda: kernel.eval("type(app.viewport.mesh_of(_m)).__name__ == 'SkinnedMesh' and "
                                   "len(app.viewport.rig.bones_of(_m)) == _sk.k"), 60, 0.3, "the sphere rig drawn")
    kernel.run("_V_before = _m.posed_vertices('lbs')")
    page.wait_for_timeout(1500)
    before = screenshot(page, canvas, screenshot_dir / "sphere-rig-before.png")
    kernel.run("app.viewport.mode.value = 'edit'")
    wait_until(lambda: kernel.eval("app.viewport.mode.value == 'edit'"), 20, 0.2, "edit mode")
    box = on_screen(page, canvas).bounding_box()
    j = kernel.eval("_first")
    x0, y0 = _page_xy(box, kernel.eval(f"_joint_ndc({j})"))
    page.mouse.move(x0, y0)
    page.mouse.down()
    wait_until(lambda: kernel.eval(f"app.viewport.rig.controller_of(_m).active == {j}"), 20, 0.1,
               "the press on the limb's first joint")
    _until_moves_arrive(page, kernel, x0, y0)
    path = [_page_xy(box, ndc) for ndc in kernel.eval("_path_ndc()")]
    for x, y in path:
        page.mouse.move(x, y, steps=2)
        page.wait_for_timeout(60)
    page.mouse.up()
    wait_until(lambda: kernel.eval("app.viewport.rig.controller_of(_m).active is None"), 20, 0.1, "the release")
    assert not kernel.eval("_m.pose.is_identity()")
    x1, y1 = path[-1]
    ndc1 = [2 * (x1 - box["x"]) / box["width"] - 1, 1 - 2 * (y1 - box["y"]) / box["height"]]
    jx, jy = _page_xy(box, kernel.eval(f"_joint_ndc({j})"))
    pixel_gap = float(np.hypot(jx - x1, jy - y1))
    ray_gap = kernel.eval(f"_ray_gap({ndc1}, {j})")
    kernel.run(OTHER_LIMBS)
    other_max, other_median, n_other = kernel.eval(
        "[float(_moved[_others].max()), float(_np.median(_moved[_others])), int(_others.sum())]")
    limb_max = kernel.eval("float(_moved[_mine].max())")
    wait_until(lambda: changed_fraction(before, screenshot(page, canvas, screenshot_dir / "sphere-rig-after.png"))
               > 0.002, 30, 0.3, "the posed limb to be drawn")
    print(f"\nsphere rig: joint {kernel.eval(f'_sk.names[{j}]')} ends {pixel_gap:.2f} px from the pointer "
          f"({ray_gap:.1e} of the model's size off its ray); the limb's vertices moved up to {limb_max:.1%}, "
          f"the other limbs' ({n_other} vertices) up to {other_max:.1e} (median {other_median:.0e}) of the model's size")
    assert limb_max > 0.02
    assert pixel_gap < 2.0 and ray_gap < 0.01, (pixel_gap, ray_gap)
    assert other_median < 1e-9
    rig_run.errors.check()
    tracebacks = kernel.errors()
    assert not tracebacks, "kernel raised:\n" + "\n\n".join(tracebacks)
