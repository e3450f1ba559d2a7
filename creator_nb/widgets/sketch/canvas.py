"""SketchCanvas: draw on the scene with a pen, a paint bucket and an eraser.

A view of :class:`creator_nb.model.scene.Scene`: the strokes live in the scene, the
canvas only shows them. Mouse and touch events from ipycanvas go through one
handler, :meth:`SketchCanvas.handle_pointer`, so tests (and other front ends)
can drive it without a browser.
"""
from __future__ import annotations

import ipywidgets as W
import numpy as np
from ipycanvas import MultiCanvas, hold_canvas

from creator_nb.pipelines.sketch.parts import depth_order
from creator_nb.pipelines.sketch.raster import DrawingCache
from creator_nb.model.scene import BODY_PART, Scene

__all__ = ["SketchCanvas"]

_TOOLS = [("Pen", "pen"), ("Fill", "fill"), ("Eraser", "eraser")]

#: The part control: draw on the body, or start a new part in front of it or behind it.
PART_CHOICES = [("Body", "body"), ("New part: in front", "front"), ("New part: behind", "back")]
_PART_TIPS = ["Draw the body: its strokes make one shape",
              "Start a new part drawn over the body, in front of it (Monster Mash's layer in front): "
              "an arm or a leg drawn this way moves on its own",
              "Start a new part drawn over the body, behind it (Monster Mash's layer behind): "
              "a tail, a far arm"]
#: Outline colours of parts in the canvas: in front, behind.
PART_COLORS = {"front": "#1f77b4", "back": "#d62728"}


class SketchCanvas(W.VBox):
    """A drawing surface with its toolbar, bound to a scene.

    Parameters
    ----------
    scene : Scene
        The scene whose strokes are drawn and edited.

    Notes
    -----
    Layer 0 shows the rendered drawing (the same image the texture is made
    from: parts behind the body first, then the body, then parts in front);
    layer 1 outlines the parts drawn over the body (dashed, blue in front, red
    behind, with their number), layer 2 shows the stroke being drawn. The
    eraser removes every stroke it touches (undo brings them back).
    """

    def __init__(self, scene: Scene | None = None, **kwargs):
        self.scene = scene if scene is not None else Scene()
        w, h = self.scene.canvas_width, self.scene.canvas_height
        self.canvas = MultiCanvas(3, width=w, height=h,
                                  layout=W.Layout(width=f"{w}px", height=f"{h}px",
                                                  border="1px solid #bbb"))
        self.canvas.add_class("creator-sketch")
        self._cache = DrawingCache(w, h)
        self._points: list | None = None  # the gesture in progress (not yet a stroke)
        self.marked = None  # (x, y) of the problem an error points at, shown until the next stroke

        self.tool = W.ToggleButtons(options=_TOOLS, value=self.scene.tool,
                                    style={"button_width": "84px"}, icons=["pencil", "tint", "eraser"],
                                    tooltips=[
                                        "Draw an outline", "Colour the area you click",
                                        "Remove the strokes you rub over"])
        self.tool.add_class("creator-tool")
        self.color = W.ColorPicker(value=self.scene.pen_color, concise=True,
                                   layout=W.Layout(width="40px"), tooltip="Pen and fill colour")
        self.width = W.FloatSlider(value=self.scene.pen_width, min=1, max=30, step=1,
                                   description="width", readout=False,
                                   layout=W.Layout(width="160px"))
        self.undo_button = W.Button(icon="undo", tooltip="Undo", layout=W.Layout(width="40px"))
        self.redo_button = W.Button(icon="repeat", tooltip="Redo", layout=W.Layout(width="40px"))
        self.clear_button = W.Button(description="Clear drawing", icon="trash",
                                     tooltip="Remove every stroke (undo brings them back)",
                                     layout=W.Layout(width="80px"))
        self.part = W.ToggleButtons(options=PART_CHOICES, value=self._part_choice(),
                                    style={"button_width": "140px"}, icons=["child", "clone", "clone"],
                                    tooltips=_PART_TIPS)
        self.part.add_class("creator-part")
        self.part_label = W.HTML(layout=W.Layout(margin="0 0 0 6px"))
        self.part_label.add_class("creator-part-label")
        self.part.observe(self._on_part_choice, "value")
        self.undo_button.add_class("creator-undo")
        self.redo_button.add_class("creator-redo")
        self.clear_button.add_class("creator-clear")
        self.tool.add_class("creator-pen")
        W.link((self.tool, "value"), (self.scene, "tool"))
        W.link((self.color, "value"), (self.scene, "pen_color"))
        W.link((self.width, "value"), (self.scene, "pen_width"))
        self.undo_button.on_click(lambda _: self.scene.undo())
        self.redo_button.on_click(lambda _: self.scene.redo())
        self.clear_button.on_click(lambda _: self.scene.clear_strokes())

        c = self.canvas
        c.on_mouse_down(lambda x, y: self.handle_pointer("down", x, y))
        c.on_mouse_move(lambda x, y: self.handle_pointer("move", x, y))
        c.on_mouse_up(lambda x, y: self.handle_pointer("up", x, y))
        c.on_mouse_out(lambda x, y: self.handle_pointer("up", x, y))
        c.on_touch_start(lambda t: self.handle_pointer("down", *t[0]) if t else None)
        c.on_touch_move(lambda t: self.handle_pointer("move", *t[0]) if t else None)
        c.on_touch_end(lambda t: self.handle_pointer("up", *t[0]) if t else self.handle_pointer("up", None, None))
        c.on_touch_cancel(lambda t: self.handle_pointer("cancel", None, None))
        c.on_client_ready(self._on_client_ready)
        self.scene.observe(self._on_strokes, "strokes")
        self.scene.observe(self._on_buttons, ["strokes"])
        self.scene.observe(self._on_scene_part, ["part", "part_side"])
        toolbar = W.HBox([self.tool, self.color, self.width, self.undo_button,
                          self.redo_button, self.clear_button],
                         layout=W.Layout(align_items="center", flex_flow="row wrap"))
        parts_bar = W.HBox([self.part, self.part_label],
                           layout=W.Layout(align_items="center", flex_flow="row wrap"))
        super().__init__([toolbar, parts_bar, self.canvas], **kwargs)
        self.redraw()
        self._on_buttons()
        self._on_scene_part()

    # -- events -------------------------------------------------------------
    # -- parts (Monster Mash's layers) ------------------------------------------
    def _part_choice(self) -> str:
        return "body" if self.scene.part == BODY_PART else self.scene.part_side

    def _on_part_choice(self, change) -> None:
        if getattr(self, "_syncing", False):
            return
        if change["new"] == "body":
            self.scene.body_part()
        else:
            self.scene.new_part(change["new"])

    def _on_scene_part(self, change=None) -> None:
        self._syncing = True
        try:
            self.part.value = self._part_choice()
        finally:
            self._syncing = False
        if self.scene.part == BODY_PART:
            self.part_label.value = "drawing the <b>body</b>"
        else:
            where = "in front of" if self.scene.part_side == "front" else "behind"
            color = PART_COLORS[self.scene.part_side]
            self.part_label.value = (f"drawing <b style='color:{color}'>part {self.scene.part}</b>, "
                                     f"{where} the body")

    def handle_pointer(self, kind: str, x, y) -> None:
        """Handle one pointer event.

        Parameters
        ----------
        kind : {'down', 'move', 'up', 'cancel'}
        x, y : float or None
            Canvas pixels.
        """
        tool = self.scene.tool
        if kind == "down":
            self.marked = None
            self.canvas[2].clear()
            if tool == "fill":
                self.scene.add_stroke([(x, y)], tool="fill", width=1.0)
                return
            self._points = [(float(x), float(y))]
            self._draw_segment(self._points[-1], self._points[-1])
        elif kind == "move":
            if self._points is None or x is None:
                return
            p = (float(x), float(y))
            self._draw_segment(self._points[-1], p)
            self._points.append(p)
        elif kind in ("up", "cancel"):
            pts, self._points = self._points, None
            self.canvas[2].clear()
            if pts is None or kind == "cancel":
                return
            if x is not None and (float(x), float(y)) != pts[-1]:
                pts.append((float(x), float(y)))
            if tool == "eraser":
                self._erase(np.asarray(pts))
            else:
                self.scene.add_stroke(pts, tool="pen")

    def _erase(self, path: np.ndarray) -> None:
        radius = max(self.scene.pen_width, 6.0)
        hit = []
        for i, s in enumerate(self.scene.strokes):
            P = s.points
            d = np.sqrt(((P[:, None, :] - path[None, :, :]) ** 2).sum(-1)).min()
            if d <= radius + s.width / 2:
                hit.append(i)
        self.scene.remove_strokes(hit)

    # -- drawing --------------------------------------------------------------
    def _draw_segment(self, a, b) -> None:
        layer = self.canvas[2]
        with hold_canvas():
            if self.scene.tool == "eraser":
                layer.stroke_style = "rgba(120, 120, 120, 0.5)"
                layer.line_width = 2 * max(self.scene.pen_width, 6.0)
            else:
                layer.stroke_style = self.scene.pen_color
                layer.line_width = self.scene.pen_width
            layer.line_cap = "round"
            layer.line_join = "round"
            layer.stroke_line(a[0], a[1], b[0], b[1])

    def mark(self, where, radius: float = 14.0) -> None:
        """Circle a place on the drawing (where an error says the problem is).

        The mark sits on the live layer: it is not part of the drawing and goes
        away with the next stroke.
        """
        layer = self.canvas[2]
        with hold_canvas():
            layer.clear()
            if where is None:
                self.marked = None
                return
            x, y = float(where[0]), float(where[1])
            self.marked = (x, y)
            layer.stroke_style = "#d00000"
            layer.line_width = 3
            layer.stroke_circle(x, y, radius)
            layer.stroke_circle(x, y, radius + 6)

    def image(self) -> np.ndarray:
        """The drawing as an (h, w, 4) uint8 image (what the texture is made from), parts in depth order."""
        return self._cache.render(depth_order(self.scene.strokes))

    def part_outlines(self):
        """``[(part, side, [(k, 2) points, ...])]`` of the parts drawn over the body (what layer 1 shows)."""
        out = {}
        for s in self.scene.strokes:
            if s.part != BODY_PART and s.tool == "pen":
                out.setdefault(s.part, (s.side, []))[1].append(s.points)
        return [(p, side, pts) for p, (side, pts) in sorted(out.items())]

    def redraw(self) -> None:
        """Show the scene's strokes, and outline the parts drawn over the body."""
        img = self.image()
        parts = self.part_outlines()
        with hold_canvas():
            self.canvas[0].put_image_data(np.ascontiguousarray(img), 0, 0)
            layer = self.canvas[1]
            layer.clear()
            for part, side, strokes in parts:
                layer.stroke_style = PART_COLORS[side]
                layer.fill_style = PART_COLORS[side]
                layer.line_width = 2
                layer.set_line_dash([6, 4])
                for P in strokes:
                    if len(P) > 1:
                        layer.stroke_lines(P.tolist())
                top = min(strokes, key=lambda P: P[:, 1].min())
                i = int(np.argmin(top[:, 1]))
                layer.font = "bold 13px sans-serif"
                layer.fill_text(f"{part} {'front' if side == 'front' else 'back'}",
                                float(top[i, 0]) + 4, float(top[i, 1]) - 4)
            layer.set_line_dash([])

    def _on_strokes(self, change=None) -> None:
        self.redraw()

    def _on_buttons(self, change=None) -> None:
        self.undo_button.disabled = not self.scene.can_undo
        self.redo_button.disabled = not self.scene.can_redo
        self.clear_button.disabled = not self.scene.strokes

    def _on_client_ready(self) -> None:
        # A page that connects after the notebook ran (Voila) gets a blank canvas
        # and ipycanvas may still point at a stale canvas: forget it, redraw.
        manager = getattr(self.canvas, "_canvas_manager", None)
        if manager is not None and hasattr(manager, "_current_canvas"):
            manager._current_canvas = None
        self.redraw()
