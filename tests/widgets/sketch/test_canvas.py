"""SketchCanvas driven by the events a browser would send."""
import numpy as np
import pytest

from creator_nb.model.scene import Scene
from creator_nb.widgets import SketchCanvas


def send(sketch, event, x=None, y=None, touches=None):
    content = {"event": event}
    if touches is not None:
        content["touches"] = [{"x": a, "y": b} for a, b in touches]
    else:
        content.update(x=x, y=y)
    sketch.canvas[-1]._handle_frontend_event(None, content, [])


def draw(sketch, pts, touch=False):
    if touch:
        send(sketch, "touch_start", touches=[pts[0]])
        for p in pts[1:]:
            send(sketch, "touch_move", touches=[p])
        send(sketch, "touch_end", touches=[])
    else:
        send(sketch, "mouse_down", *pts[0])
        for p in pts[1:]:
            send(sketch, "mouse_move", *p)
        send(sketch, "mouse_up", *pts[-1])


def ring(cx=300, cy=220, r=90, n=50):
    t = np.linspace(0, 2 * np.pi, n)
    return [(float(cx + r * np.cos(a)), float(cy + r * np.sin(a))) for a in t]


@pytest.fixture
def sketch():
    return SketchCanvas(Scene())


def test_mouse_stroke_lands_in_the_scene_with_the_pen(sketch):
    sketch.color.value = "#ff0000"          # the toolbar sets the scene's pen
    sketch.width.value = 7
    draw(sketch, ring())
    (s,) = sketch.scene.strokes
    assert s.tool == "pen" and s.color == "#ff0000" and s.width == 7
    assert np.allclose(s.points, ring())
    # the drawing layer shows it: the rendered image has red pixels on the ring
    img = sketch.image()
    assert tuple(img[220, 390, :3]) == (255, 0, 0)


def test_touch_stroke(sketch):
    draw(sketch, ring(), touch=True)
    assert len(sketch.scene.strokes) == 1 and len(sketch.scene.strokes[0].points) == len(ring())


def test_fill_tool_paints_inside(sketch):
    draw(sketch, ring())
    sketch.tool.value = "fill"
    sketch.color.value = "#00ff00"
    send(sketch, "mouse_down", 300, 220)
    send(sketch, "mouse_up", 300, 220)
    assert [s.tool for s in sketch.scene.strokes] == ["pen", "fill"]
    assert tuple(sketch.image()[220, 300, :3]) == (0, 255, 0)
    assert tuple(sketch.image()[10, 10, :3]) == (255, 255, 255)


def test_eraser_removes_touched_strokes_and_undo_restores(sketch):
    draw(sketch, ring())
    draw(sketch, ring(100, 100, 20))
    sketch.tool.value = "eraser"
    draw(sketch, [(390, 215), (390, 225)])       # rub over the big ring only
    assert len(sketch.scene.strokes) == 1
    assert np.allclose(sketch.scene.strokes[0].points[0], (120, 100))
    sketch.undo_button.click()
    assert len(sketch.scene.strokes) == 2
    sketch.redo_button.click()
    assert len(sketch.scene.strokes) == 1


def test_clear_and_buttons_follow_the_scene(sketch):
    assert sketch.clear_button.disabled and sketch.undo_button.disabled
    draw(sketch, ring())
    assert not sketch.clear_button.disabled and not sketch.undo_button.disabled
    sketch.clear_button.click()
    assert sketch.scene.strokes == [] and sketch.clear_button.disabled
    sketch.undo_button.click()
    assert len(sketch.scene.strokes) == 1


def test_two_canvases_on_one_scene_stay_in_step():
    scene = Scene()
    a, b = SketchCanvas(scene), SketchCanvas(scene)
    draw(a, ring())
    assert np.array_equal(a.image(), b.image())
    b.tool.value = "fill"
    assert a.tool.value == "fill"


def test_move_without_down_and_cancel_do_nothing(sketch):
    send(sketch, "mouse_move", 10, 10)
    send(sketch, "mouse_up", 10, 10)
    send(sketch, "touch_start", touches=[(5, 5)])
    send(sketch, "touch_cancel", touches=[])
    assert sketch.scene.strokes == []


def test_the_part_control_starts_parts_in_front_and_behind_and_the_canvas_outlines_them():
    import numpy as np
    from creator_nb.model.scene import Scene
    from creator_nb.widgets.sketch.canvas import PART_CHOICES, SketchCanvas

    scene = Scene()
    sketch = SketchCanvas(scene)
    assert [v for _, v in PART_CHOICES] == ["body", "front", "back"]
    assert "Monster Mash" in " ".join(sketch.part.tooltips)
    t = np.linspace(0, 2 * np.pi, 40)

    def draw(cx, cy, r):
        pts = np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])
        sketch.handle_pointer("down", *pts[0])
        for p in pts[1:]:
            sketch.handle_pointer("move", *p)
        sketch.handle_pointer("up", *pts[-1])

    draw(300, 220, 100)
    sketch.part.value = "front"
    draw(220, 220, 40)
    sketch.part.value = "back"
    draw(380, 220, 40)
    assert [(s.part, s.side) for s in scene.strokes] == [(0, "front"), (1, "front"), (2, "back")]
    assert "part 2" in sketch.part_label.value and "behind" in sketch.part_label.value
    assert [(p, side) for p, side, _ in sketch.part_outlines()] == [(1, "front"), (2, "back")]
    sketch.part.value = "body"
    assert scene.part == 0 and "body" in sketch.part_label.value
    scene.new_part("front")                      # the scene drives the control too
    assert sketch.part.value == "front" and scene.part == 3
    # behind the body: hidden by it in the drawing (and the texture), in front: over it
    img = sketch.image()
    assert img.shape == (scene.canvas_height, scene.canvas_width, 4)
