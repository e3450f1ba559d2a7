"""End-to-end: every paper's animation from the app's buttons, in JupyterLab with real mouse events.

One notebook session, three flows:

1. MagicToon's moves and AnimatedDrawings' motions: *Add move*, a BVH file chosen in the
   *Motion file* upload (the status names the joint map), the clip picked in the timeline's
   menu, played in the browser; then *Export video* (a see-through GIF) with the progress bar.
2. CREATOR's whole-model keys and Monster Mash's recording: a slot, the *x* slider dragged with
   the mouse, *set key*; then *record* and *play*, a joint dragged in the 3-D view while it plays:
   keys at the frames it was dragged through.
3. A character that is not a person: a four-legged figure rigged with the sphere mesh (its chains
   named in the names box by typing), a retarget file and a BVH file uploaded: its legs walk.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterator

import pytest

from .app_page import (APP_NOTEBOOK, JOINT_NDC, NDC, STICK_FIGURE, choose_file, no_kernel_tracebacks,
                       page_xy, until_moves_arrive)
from .conftest import NotebookRun, changed_fraction, notebook_session, on_screen, screenshot, wait_until, wait_visible

pytestmark = pytest.mark.e2e

#: Kernel code: the rigged stick figure ``_m`` as the app's only model, no clips, and the 3-D view's
#: projections of points and joints (``_ndc``, ``_joint_ndc``).
FIGURE = NDC + JOINT_NDC + STICK_FIGURE + """
app.scene.models = [_m]
app.scene.selection = 0
app.scene.clips = []
"""

SETUP = FIGURE + """
app.show_tab("Animate")   # moves, motion files, video: the Animate tab
"""


def _bvh(tmp: Path, family: str = "cmu") -> Path:
    """A BVH file of the built-in walk, its joints named as ``family`` names them (made here, not shipped)."""
    from creator_nb.io.bvh import write_bvh
    from creator_nb.pipelines.animate.motion_files import clip_motion
    from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure
    from creator_nb.pipelines.animate.retarget import family_names
    h = stick_figure(detail=3)
    return write_bvh(clip_motion(builtin_motion("walk", model=h), h.skeleton, family_names(family)),
                     tmp / f"walk_{family}.bvh")


@pytest.fixture(scope="module")
def run(browser: Any, lab_server: Any) -> Iterator[NotebookRun]:
    with notebook_session(browser, lab_server, APP_NOTEBOOK, setup=SETUP,
                          ready="type(app.viewport.mesh_of(_m)).__name__ == 'SkinnedMesh'",
                          scroll_to=".creator-motion-panel") as r:
        yield r


def _status(kernel) -> str:
    return kernel.eval("app.animate_panel.motions.status.value")


def test_moves_motion_files_and_video(run: NotebookRun, tmp_path: Path, screenshot_dir: Path) -> None:
    page, kernel = run.page, run.kernel
    panel = on_screen(page, ".creator-motion-panel")
    panel.locator("select").first.select_option(label="wave")
    on_screen(page, ".creator-add-move").click()
    wait_until(lambda: kernel.eval("len(app.scene.clips) == 1 and app.timeline.clip.name == 'figure wave'"),
               30, 0.2, "the wave clip")
    # a BVH file through the upload's file chooser: retargeted, the map named in the status
    choose_file(page, ".creator-bvh-upload", _bvh(tmp_path, "mixamo"))
    wait_until(lambda: kernel.eval("len(app.scene.clips) == 2"), 60, 0.3, "the uploaded motion's clip")
    assert "Mixamo/Rokoko" in _status(kernel)
    wait_until(lambda: on_screen(page, ".creator-motion-status").inner_text().count("Mixamo/Rokoko"), 20, 0.2,
               "the status in the page")
    # both clips are in the timeline's menu; the first one is picked there
    menu = on_screen(page, ".creator-timeline select")
    assert menu.locator("option").count() == 2
    menu.select_option(index=0)
    wait_until(lambda: kernel.eval("app.scene.clip_index == 0"), 20, 0.2, "the menu's pick")
    # it plays in the browser
    canvas = ".creator-viewport canvas"
    on_screen(page, ".creator-timeline-play").click()
    wait_until(lambda: kernel.eval("app.timeline.playing and len(app.timeline._actions) == 1"), 30, 0.2,
               "playing")
    shots = [screenshot(page, canvas)]
    page.wait_for_timeout(700)
    shots.append(screenshot(page, canvas, screenshot_dir / "motions-playing.png"))
    assert changed_fraction(*shots) > 0.002, "the wave does not move on the screen"
    on_screen(page, ".creator-timeline-play").click()
    wait_until(lambda: not kernel.eval("app.timeline.playing"), 20, 0.2, "paused")
    # Export video: a see-through GIF, the progress bar shown while it is filmed
    kernel.run("import os as _os; _os.chdir(%r); app.scene.fps = 8" % str(tmp_path))
    kernel.run("_seen = []; app.progress.observe(lambda c: _seen.append(c['new']), 'value')")
    panel.locator("select").nth(1).select_option(label="see-through GIF")
    on_screen(page, ".creator-export-video").click()
    wait_until(lambda: "Wrote" in _status(kernel) or "error" in _status(kernel), 180, 0.5, "the video")
    assert "Wrote" in _status(kernel), _status(kernel)
    gif = tmp_path / "animation.gif"
    assert gif.exists() and gif.stat().st_size > 0
    assert kernel.eval("len(_seen) > 3 and max(_seen) == 1.0")
    wait_visible_link = on_screen(page, ".creator-motion-status a.creator-download")
    wait_visible_link.wait_for(state="visible", timeout=20_000)
    from PIL import Image
    im = Image.open(gif)
    assert im.n_frames == kernel.eval("len(__import__('creator_nb.pipelines.animate.video', fromlist=['x'])"
                                      ".frame_times(app.timeline.clip, 8))")
    assert im.info.get("transparency") is not None
    run.errors.check()


def test_whole_model_keys_and_recording(run: NotebookRun, screenshot_dir: Path) -> None:
    page, kernel = run.page, run.kernel
    kernel.run("app.scene.clips = []; app.scene.current_time = 0.0")
    timeline = on_screen(page, ".creator-timeline")
    timeline.scroll_into_view_if_needed()
    # slot 4, the x slider dragged right with the mouse, set key
    timeline.locator(".creator-timeline-slots button").nth(3).click()
    wait_until(lambda: kernel.eval("abs(app.scene.current_time - 1.5) < 1e-6"), 20, 0.2, "slot 4")
    on_screen(page, ".creator-model-keys-toggle").click()    # the whole-model sliders show on demand
    wait_visible(page, ".creator-model-key .noUi-handle", timeout=30)
    handle = on_screen(page, ".creator-model-key .noUi-handle")
    box = handle.bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    for i in range(1, 9):
        page.mouse.move(box["x"] + box["width"] / 2 + 5 * i, box["y"] + box["height"] / 2)
        page.wait_for_timeout(30)
    page.mouse.up()
    wait_until(lambda: kernel.eval("app.timeline.move_x.value > 0"), 20, 0.2, "the x slider")
    timeline.locator("button", has_text="set key").first.click()
    wait_until(lambda: kernel.eval("app.timeline.clip is not None and len(app.timeline.clip.model_times) == 2"),
               20, 0.2, "a whole-model key")
    x = kernel.eval("float(app.timeline.clip.model_position[-1][0])")
    assert x > 0 and kernel.eval("app.timeline.clip.n_keys == 1")
    # record, play, drag the left hand while it plays
    timeline.locator("button", has_text="record").first.click()
    wait_until(lambda: kernel.eval("app.timeline._recording"), 20, 0.2, "record on")
    toggle = on_screen(page, ".creator-viewport-mode")
    toggle.get_by_text("edit", exact=True).click()
    wait_until(lambda: kernel.eval("app.viewport.mode.value == 'edit'"), 20, 0.2, "edit mode")
    kernel.run("app.scene.current_time = 0.0")
    on_screen(page, ".creator-timeline-play").click()
    wait_until(lambda: kernel.eval("app.timeline.recording_live"), 20, 0.2, "recording")
    hand = kernel.eval("_m.skeleton.index('left_hand')")
    canvas = on_screen(page, ".creator-viewport canvas")
    box = canvas.bounding_box()
    ndc = kernel.eval(f"_joint_ndc({hand})")
    x0, y0 = page_xy(box, ndc)
    page.mouse.move(x0, y0)
    page.mouse.down()
    wait_until(lambda: kernel.eval(f"app.viewport.rig.controller_of(_m).active == {hand}"), 30, 0.1,
               "the press on the hand")
    until_moves_arrive(page, kernel, x0, y0, "app.viewport.rig.controller_of(_m).n_moves")
    for i in range(1, 25):
        page.mouse.move(x0 + 3 * i, y0 - 4 * i)
        page.wait_for_timeout(60)
    page.mouse.up()
    wait_until(lambda: kernel.eval("app.timeline.recorded_frames >= 3"), 30, 0.2, "recorded frames")
    on_screen(page, ".creator-timeline-play").click()
    wait_until(lambda: not kernel.eval("app.timeline.playing"), 20, 0.2, "paused")
    n = kernel.eval("app.timeline.clip.n_keys")
    assert n >= 4, f"only {n} keys after recording"
    # the recorded keys play back: scrubbing to one poses the model as it was keyed
    kernel.run("app.timeline.handle({'type': 'record', 'value': False})")
    kernel.run("_t = float(app.timeline.clip.times[-1]); app.timeline.handle({'type': 'scrub', 'value': _t})")
    wait_until(lambda: kernel.eval("bool(_np.allclose(_m.pose.rotations, app.timeline.clip.sample(_t).rotations))")
               or kernel.eval("len(app.timeline._actions) > 0"), 20, 0.2, "the model posed as keyed")
    screenshot(page, ".creator-viewport canvas", screenshot_dir / "motions-recorded.png")
    run.errors.check()


FOUR_LEGS = """
from creator_nb.algorithms.rig.sqem import SphereMesh as _SM
from creator_nb.pipelines.animate.motions import four_legged as _fl
_a = _fl(length=1.6, detail=8)
_J, _names = _a.skeleton.J - [0.0, 0.8, 0.0], list(_a.skeleton.names)
_a.V = _a.V - [0.0, 0.8, 0.0]
_a.skeleton = None
app.scene.clips = []
app.scene.models = [_a]
app.scene.selection = 0
app.show_tab('Rig')
app.rig_panel.method.value = 'spheres'
app.rig_panel.linker.set_spheres(_SM(centers=_J, radii=_np.full(len(_J), 0.04), edges=_np.zeros((0, 2), _np.int64),
                                     vertex_sphere=_np.zeros(0, _np.int64)))
for _ch in [[0, 1, 2, 3], [0, 4], [1, 5, 6, 7], [1, 8, 9, 10], [0, 11, 12, 13], [0, 14, 15, 16]]:
    app.rig_panel.linker.new_chain()
    for _i in _ch:
        app.rig_panel.linker.link(_i)
"""


def test_four_legged_figure_takes_a_motion_through_a_retarget_file(run: NotebookRun, tmp_path: Path) -> None:
    from creator_nb.pipelines.animate.motions import FOUR_LEGGED_CMU, retarget_yaml
    page, kernel = run.page, run.kernel
    kernel.run(FOUR_LEGS)
    names = kernel.eval("_names")
    # typed with the keyboard (the page may still be settling after the earlier flows: focus, not a click)
    box = wait_visible(page, ".creator-sphere-names input", timeout=60)
    box.focus()
    page.keyboard.press("Control+A")
    page.keyboard.type(", ".join(names))
    page.keyboard.press("Enter")
    wait_until(lambda: kernel.eval("app.rig_panel.linker.names.value.count(',') == %d" % (len(names) - 1)), 20, 0.2,
               "the names typed")
    rig_button = on_screen(page, ".creator-rig")
    rig_button.focus()
    page.keyboard.press("Enter")                # the Rig button, pressed from the keyboard
    wait_until(lambda: kernel.eval("_a.skeleton is not None"), 120, 0.5, "the rig")
    rigged = kernel.eval("list(_a.skeleton.names)")
    # the spheres' joints keep their order and the typed names; each branch's own joint comes after
    # them, named for its two spheres (creator_nb.pipelines.rig.rigging.chains_to_skeleton)
    assert rigged[:len(names)] == names and all(">" in n for n in rigged[len(names):]), rigged
    yaml_path = tmp_path / "four_legs.yaml"
    yaml_path.write_text(retarget_yaml(FOUR_LEGGED_CMU))
    # (after the rig the page may still be moving: the uploads are pressed from the keyboard)
    kernel.run("app.show_tab('Animate')")       # the joint map and motion file uploads are in its tab
    wait_visible(page, ".creator-map-upload", timeout=60)
    choose_file(page, ".creator-map-upload", yaml_path, keyboard=True)
    # held for the next motion file (and, when one was uploaded before, tried on it at once: here the
    # Mixamo walk of the first flow, which this CMU map does not fit; the status says so)
    try:
        wait_until(lambda: "four_legs.yaml" in _status(kernel), 60, 0.2, "the joint map held")
    except TimeoutError as exc:
        raise AssertionError(f"{exc}; status: {_status(kernel)!r}; "
                             f"upload: {kernel.eval('len(app.animate_panel.motions.map_upload.value)')}") from None
    n = kernel.eval("len(app.scene.clips)")
    choose_file(page, ".creator-bvh-upload", _bvh(tmp_path, "cmu"), keyboard=True)
    wait_until(lambda: kernel.eval(f"len(app.scene.clips) == {n + 1}"), 60, 0.3, "the animal's clip")
    assert "retarget file four_legs.yaml" in _status(kernel)
    assert kernel.eval("bool(_np.ptp(app.timeline.clip.rotations[:, _names.index('left_back_hip'), 0]) > 0.05)")
    no_kernel_tracebacks(kernel)
    run.errors.check()
