import numpy as np
import pytest

from creator_nb.pipelines.animate.motions import builtin_motion, stick_figure
from creator_nb.model.scene import Scene
from creator_nb.widgets.animate.panel import AnimatePanel
from creator_nb.widgets.timeline import Timeline
from creator_nb.widgets.view.viewport import Viewport


@pytest.fixture
def setup():
    s = Scene()
    m = stick_figure(height=1.6)
    s.models = [m]
    s.selection = 0
    run = builtin_motion("run", m.skeleton)
    run.target = m.name
    s.clips = [run]
    vp = Viewport(s)
    tl = Timeline(s, vp)
    return s, m, vp, tl, AnimatePanel(s, vp, tl)


def test_animate_places_an_end_copy_the_user_moves(setup):
    s, m, vp, tl, panel = setup
    panel.handle({"type": "animate"})
    clip = panel.clip
    assert clip in s.clips and tl.clip is clip and panel.ghost is not None
    assert np.allclose(clip.pivot, 0.5 * (m.V.min(0) + m.V.max(0)))
    # the ghost shows the end point: the model's centre moved by the offset
    assert np.allclose(np.asarray(panel.ghost.position), clip.node_transform(clip.end_time)[0])
    panel.turn.value = 90
    panel.grow.value = 2.0
    end = clip.transform_points(m.V, clip.end_time)
    centre = clip.transform_points(clip.pivot[None], clip.end_time)[0]
    assert np.allclose(centre, clip.pivot + [panel.dx.value, 0, 0], atol=1e-9)
    assert np.isclose(np.ptp(end[:, 1]), 2 * np.ptp(m.V[:, 1]))
    # dragging the copy: its centre goes to the dropped point
    target = clip.pivot + [0.3, 0.4, 0.0]
    panel.handle({"type": "drag_end", "point": target})
    assert np.allclose(clip.transform_points(clip.pivot[None], clip.end_time)[0], target)
    assert np.isclose(panel.dy.value, 0.4)
    # and through the ghost's drag controller, as the browser's pickers would
    ctl = panel.ghost_drag
    vp.mode.value = "edit"
    ctl.handle({"type": "press", "object": panel.ghost, "point": tuple(target)})
    ctl.handle({"type": "move", "object": ctl.plane, "point": tuple(target + [0.1, 0, 0])})
    ctl.handle({"type": "release", "object": ctl.plane, "point": tuple(target + [0.1, 0, 0])})
    assert np.allclose(clip.transform_points(clip.pivot[None], clip.end_time)[0], target + [0.1, 0, 0])


def test_draw_a_path_on_the_ground_and_run_along_it(setup):
    s, m, vp, tl, panel = setup
    panel.handle({"type": "path_mode", "value": True})
    assert panel.ground.visible and vp.mode.value == "edit"
    ground = panel.ground.position[1]
    assert np.isclose(ground, m.V[:, 1].min())
    xs = np.linspace(-1.5, 1.5, 30)
    pts = [(x, ground, 0.4 * np.sin(2 * x) + 0.01 * (-1) ** i) for i, x in enumerate(xs)]
    panel.handle({"type": "down", "point": pts[0]})
    for p in pts[1:-1]:
        panel.handle({"type": "move", "point": p})
    panel.handle({"type": "up", "point": pts[-1]})
    clip = s.clips[-1]
    assert clip.name.endswith("along a path") and tl.clip is clip
    assert clip.n_keys > 0                                 # the run plays along the path
    V0 = clip.transform_points(m.V, 0.0)
    assert np.isclose(V0[:, 1].min(), m.V[:, 1].min())   # stays on the ground
    c_end = clip.transform_points(m.V, clip.end_time - 1e-9).mean(0)
    assert np.allclose(c_end[[0, 2]], [1.5, 0.4 * np.sin(3)], atol=0.05)
    assert "Path:" in panel.status.value


def test_a_path_with_a_loop_is_refused(setup):
    s, m, vp, tl, panel = setup
    n = len(s.clips)
    panel.handle({"type": "path_mode", "value": True})
    u = np.linspace(-0.8, np.pi + 0.8, 60)
    pts = np.column_stack([np.sin(u), np.zeros_like(u), np.sin(u) * np.cos(u)])
    panel.handle({"type": "down", "point": pts[0]})
    for p in pts[1:]:
        panel.handle({"type": "move", "point": p})
    panel.handle({"type": "up", "point": pts[-1]})
    assert len(s.clips) == n and "crosses itself" in panel.status.value
    panel.handle({"type": "down", "point": (0, 0, 0)})
    panel.handle({"type": "up", "point": (0, 0, 0)})
    assert len(s.clips) == n and "single point" in panel.status.value


def test_the_end_copy_goes_with_its_model(setup):
    """Make 3D again (or Open) replaces the model: its end copy and sliders go; Animate brings them back."""
    s, m, vp, tl, panel = setup
    panel.handle({"type": "animate"})
    assert panel.ghost.visible and panel.end_box.layout.display == "flex"
    other = stick_figure(height=1.2)
    s.set_models([other])
    assert not panel.ghost.visible and panel.end_box.layout.display == "none" and panel.clip is None
    panel.handle({"type": "drag_end", "point": (1.0, 0.0, 0.0)})      # a stale drag does nothing
    panel.handle({"type": "animate"})
    assert panel.ghost.visible and panel.model is other
    s.clips = [c for c in s.clips if c is not panel.clip]              # its clip deleted
    assert not panel.ghost.visible


def _ndc(vp, X):
    """Normalised device coordinates (k, 2) of world points in the viewport's camera."""
    from creator_nb.pictures.view_setup import Camera
    cam = Camera(position=tuple(vp.camera.position), target=tuple(vp.controls.target),
                 up=tuple(vp.camera.up), fov=vp.camera.fov)
    Xc = np.column_stack([X, np.ones(len(X))]) @ cam.view_matrix().T
    t = np.tan(np.radians(vp.camera.fov) / 2)
    aspect = vp.renderer.width / vp.renderer.height
    return np.column_stack([Xc[:, 0] / (-Xc[:, 2] * t * aspect), Xc[:, 1] / (-Xc[:, 2] * t)])


@pytest.mark.parametrize("height", [0.5, 1.6, 6.0])
def test_the_end_copy_shows_in_the_view_beside_the_model_and_is_marked_end(height):
    s = Scene()
    m = stick_figure(height=height)
    s.set_models([m])
    vp = Viewport(s, width=420, height=420)
    panel = AnimatePanel(s, vp, Timeline(s, vp))
    s.current_time = 1.2                            # wherever the user left the time
    panel.handle({"type": "animate"})
    assert s.current_time == 0 and np.allclose(vp.mesh_of(m).position, 0)   # the start state
    end = panel.end_vertices()
    for X in (m.V, end):                            # both in the camera's view
        assert np.all(np.abs(_ndc(vp, X)) < 1.0)
    assert end[:, 0].min() > m.V[:, 0].max()        # beside the model, not over it
    assert panel.ghost.visible and panel.ghost in vp.three.children
    label = panel.end_label
    assert label.visible and label in vp.three.children and label.material.depthTest is False
    assert label.position[1] > end[:, 1].max()      # the "end" label floats over the copy
    assert abs(label.position[0] - (end[:, 0].min() + end[:, 0].max()) / 2) < 1e-6
    assert "end" in panel.status.value
    # dragged far to the left, the label goes with it
    panel.handle({"type": "drag_end", "point": panel.clip.pivot + [-height, 0, 0]})
    assert label.position[0] == pytest.approx(panel.clip.pivot[0] - height)
    assert panel.dx.min <= -height                   # the sliders reach as far as the drag


@pytest.mark.parametrize("azimuth", [0.0, 90.0, -135.0])
def test_the_end_copy_stands_to_the_right_on_the_screen_however_the_view_is_turned(azimuth):
    from creator_nb.pictures.view_setup import DEFAULT_CAMERA
    s = Scene()
    m = stick_figure(height=1.6)
    s.set_models([m])
    vp = Viewport(s)
    turned = DEFAULT_CAMERA.orbit(elevation=20.0, azimuth=azimuth)   # as the user left the view
    vp.camera.position = list(turned.position)
    panel = AnimatePanel(s, vp, Timeline(s, vp))
    panel.handle({"type": "animate"})
    model, end = _ndc(vp, m.V), _ndc(vp, panel.end_vertices())
    assert np.all(np.abs(model) < 1) and np.all(np.abs(end) < 1)
    assert end[:, 0].min() > model[:, 0].max()                      # beside it on the screen
    assert np.isclose(panel.clip.model_position[-1, 1], 0.0)       # on the ground, not lifted
    depth = panel.clip.model_position[-1, 2]
    panel.grow.value = 1.5                                          # a slider keeps the depth
    assert np.isclose(panel.clip.model_position[-1, 2], depth)
