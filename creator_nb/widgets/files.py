"""SceneFiles: the app's Save, Open and Export GLB, with the file name they use.

Saving writes the scene file (:meth:`creator_nb.model.scene.Scene.save`: the drawing, the
models, rigs, clips and everything else the scene holds); opening replaces the app's scene
with a file's (undo brings the drawing back); exporting writes binary glTF for Blender,
three.js or a phone's AR viewer (:func:`creator_nb.io.gltf.export_glb`) and offers it as a
download. Bad input (a broken file, a full disk) is a :class:`~creator_nb.errors.CreatorError`
said in the status line; anything else is a bug, logged with its traceback (logger
``creator_nb``) while the status line stays friendly.
"""
from __future__ import annotations

import html
import logging
import os
import tempfile

import ipywidgets as W

from creator_nb.errors import CreatorError

__all__ = ["SceneFiles"]

#: Unexpected errors (bugs, not bad input) go here with their traceback, for bug reports.
log = logging.getLogger(__name__)


class SceneFiles:
    """The file name box and the Save, Open and Export GLB buttons of a scene (the app lays them out).

    Parameters
    ----------
    scene : creator_nb.model.scene.Scene
    say : callable(text, kind)
        The status line (``kind`` in ``info ok warn error``; ``text`` is HTML).
    on_opened : callable(), optional
        Called after a file replaced the scene.
    """

    def __init__(self, scene, say, on_opened=None):
        self.scene, self.say, self.on_opened = scene, say, on_opened
        self.file_name = W.Text(value="my_sketch.creator.zip", layout=W.Layout(width="200px"),
                                tooltip="File name to save the scene (drawing and models) to")
        self.save_button = W.Button(description="Save", icon="save", layout=W.Layout(width="80px"),
                                      tooltip="Save the scene (drawing, models, rigs, clips) to the file named on the left")
        self.open_upload = W.FileUpload(accept=".zip", multiple=False, description="Open scene",
                                        tooltip="Open a saved scene (.creator.zip); undo brings the current drawing back",
                                        layout=W.Layout(width="120px"))
        self.export_button = W.Button(description="Export GLB", icon="download", layout=W.Layout(width="120px"),
                                      tooltip="Write the models (with rig and animations) as a .glb file "
                                              "for Blender, three.js or a phone's AR viewer")
        self.export_button.add_class("creator-export")
        self.export_button.on_click(lambda _: self.export_glb())
        self.save_button.on_click(lambda _: self.save_scene())
        self.open_upload.observe(self._on_upload, "value")

    @property
    def widgets(self) -> list:
        """The file name box and the buttons, in the order the app shows them."""
        return [self.file_name, self.save_button, self.open_upload, self.export_button]

    #: What :meth:`step` returns when the step failed (the status line says why).
    FAILED = object()

    def step(self, step, what: str, path, keep: str):
        """Run ``step()``; a CreatorError goes to the status line, anything else is logged as a bug.

        Returns what ``step`` returns, or ``FAILED`` (the status line then says why).
        """
        try:
            return step()
        except CreatorError as exc:
            self.say("⚠ " + html.escape(exc.user_message()), "error")
        except Exception as exc:  # a bug: log it, keep the UI friendly
            log.exception("%s %r failed unexpectedly", what.capitalize(), str(path))
            self.say(f"⚠ Something went wrong while {what} ({html.escape(type(exc).__name__)}). "
                     f"{keep}", "error")
        return self.FAILED

    def save_scene(self, path=None) -> bool:
        """Save the scene (drawing and models) to ``path`` (default: the file name box)."""
        path = path or self.file_name.value.strip() or "my_sketch.creator.zip"
        written = self.step(lambda: self.scene.save(path), "saving", path,
                                  "Your work is still here; try another file name.")
        if written is self.FAILED:
            return False
        self.say(f"Saved the scene to {html.escape(str(written))}.", "ok")
        return True

    #: Exports up to this size also get a download link in the status line (Voila: the file is on the server).
    DOWNLOAD_LINK_BYTES = 20 << 20

    def export_glb(self, path=None) -> bool:
        """Write the scene's models, rigs and clips as binary glTF to ``path``.

        The default path is the file name box's, ending in ``.glb``. The status
        line says where it went, names the models whose hand-made pose the file
        shows, and offers the file for download.
        """
        import base64
        from pathlib import Path
        from creator_nb.io.gltf import export_glb, still_posed_models

        if path is None:
            name = self.file_name.value.strip() or "my_sketch.creator.zip"
            for ext in (".creator.zip", ".zip"):
                if name.endswith(ext):
                    name = name[: -len(ext)]
                    break
            path = name + ".glb"
        written = self.step(lambda: Path(export_glb(self.scene, path)), "exporting", path,
                                  "Your work is still here.")
        if written is self.FAILED:
            return False
        size = written.stat().st_size
        link = ""
        if size <= self.DOWNLOAD_LINK_BYTES:
            data = base64.b64encode(written.read_bytes()).decode("ascii")
            link = (f" <a download='{html.escape(written.name)}' href='data:model/gltf-binary;base64,{data}'"
                    " class='creator-download'>Download it</a>.")
        posed = still_posed_models(self.scene)
        pose = "" if not posed else (
            f" The pose of {html.escape(posed[0])} is included (no clip moves its bones)." if len(posed) == 1
            else f" The poses of {html.escape(', '.join(posed))} are included (no clip moves their bones).")
        self.say(f"Exported {html.escape(str(written))} ({size / 1e6:.1f} MB).{pose}{link}", "ok")
        return True

    def open_scene(self, path, name=None) -> bool:
        """Open a scene file into this app (undo brings the previous drawing back).

        ``name`` is what the status line calls the file (an upload's own name).
        """
        from creator_nb.model.scene import Scene
        loaded = self.step(lambda: Scene.load(path), "opening the file", path, "Your drawing is kept.")
        if loaded is self.FAILED:
            return False
        self.scene.replace_with(loaded)
        if self.on_opened is not None:
            self.on_opened()
        self.say(f"Opened {html.escape(str(name or path))}: {len(loaded.strokes)} strokes, "
                 f"{len(loaded.models)} model(s). Undo brings your previous drawing back.", "ok")
        return True

    def _on_upload(self, change) -> None:
        files = change["new"]
        if not files:
            return
        item = files[0]
        data = bytes(item["content"]) if isinstance(item, dict) else bytes(item.content)
        name = item.get("name") if isinstance(item, dict) else getattr(item, "name", None)
        fd, tmp = tempfile.mkstemp(suffix=".creator.zip")
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            self.open_scene(tmp, name=name)
        finally:
            os.unlink(tmp)
            self.open_upload.value = ()  # so choosing the same file again opens it again
