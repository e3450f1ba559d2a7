"""PoseBar: the bar under the 3-D view for rigged models: what they show, undo / redo / rest pose.

It belongs to a :class:`~creator_nb.widgets.view.rig_view.RigView` and shows only while a
model is rigged. Its buttons act on the rigged model the view names (``target``: the
selected one, else the first). Pose changes are the model's own undo history
(:meth:`creator_nb.model.scene.Model.undo_pose`); the bar keeps no state of its own
beyond the joint message it shows, which goes when the model it was about does.
"""
from __future__ import annotations

import html
from collections.abc import Callable

import ipywidgets as W

from creator_nb.model.skeleton import Pose

__all__ = ["DISPLAY_MODES", "PoseBar"]

#: What the rigged meshes show.
DISPLAY_MODES = ("texture", "weights", "wireframe", "normals")


class PoseBar(W.HBox):
    """Display mode, undo / redo / rest pose, the root's freedom, and the rig's messages.

    Parameters
    ----------
    scene : creator_nb.model.scene.Scene
    target : callable() -> Model or None
        The rigged model the buttons act on now.
    """

    def __init__(self, scene, target: Callable):
        self.target = target
        self.display = W.Dropdown(options=list(DISPLAY_MODES), value="texture", description="show",
                                  layout=W.Layout(width="190px"))
        self.move_root = W.Checkbox(value=False, indent=False, description="dragging the hips moves the whole model",
                                    tooltip="The root joint: CREATOR keeps it fixed; tick to translate the whole model by dragging it")
        self.undo_button = W.Button(description="undo pose", icon="undo", layout=W.Layout(width="110px"),
                                      tooltip="Undo the last joint drag")
        self.redo_button = W.Button(description="redo pose", icon="repeat", layout=W.Layout(width="110px"),
                                      tooltip="Redo the joint drag you undid")
        self.rest_button = W.Button(description="stand straight", icon="male", layout=W.Layout(width="110px"),
                                      tooltip="Back to the rest pose (every joint as rigged)")
        self.info = W.HTML("")
        #: Also called with every message (text, kind), e.g. the app's status line.
        self.on_message = None
        self.undo_button.on_click(lambda _: self.undo())
        self.redo_button.on_click(lambda _: self.redo())
        self.rest_button.on_click(lambda _: self.rest_pose())
        super().__init__([self.display, self.undo_button, self.redo_button, self.rest_button,
                          self.move_root, self.info],
                         layout=W.Layout(flex_flow="row wrap", align_items="center", display="none"))
        self._shown_models = list(scene.models)
        scene.observe(self._on_models, "models")

    def undo(self) -> bool:
        """Undo the last pose change of the target model."""
        m = self.target()
        ok = bool(m is not None and m.undo_pose())
        self.refresh()
        return ok

    def redo(self) -> bool:
        """Redo the last undone pose change of the target model."""
        m = self.target()
        ok = bool(m is not None and m.redo_pose())
        self.refresh()
        return ok

    def rest_pose(self) -> None:
        """Back to the rest pose (undoable)."""
        m = self.target()
        if m is not None:
            m.set_pose(Pose.identity(m.skeleton))
            self.refresh()

    def refresh(self, shown: bool | None = None) -> None:
        """Enable the buttons the target model allows; ``shown``: whether any model is rigged (the bar shows)."""
        if shown is not None:
            self.layout.display = None if shown else "none"   # the bar is for rigged models only
        m = self.target()
        self.undo_button.disabled = not (m is not None and m.can_undo_pose)
        self.redo_button.disabled = not (m is not None and m.can_redo_pose)
        self.rest_button.disabled = m is None

    def say(self, text: str, kind: str = "info") -> None:
        """Show ``text`` (plain) in the bar and pass it, escaped, to ``on_message``."""
        self.info.value = f"<span class='creator-rig-info'>{html.escape(text)}</span>"
        if self.on_message is not None:
            self.on_message(html.escape(text), kind)

    def _on_models(self, change) -> None:
        """A model the joint message may be about went (Make 3D, Open): the message goes too."""
        new = list(change["new"])
        if any(not any(m is n for n in new) for m in self._shown_models):
            self.info.value = ""
        self._shown_models = new
