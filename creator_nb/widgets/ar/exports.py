"""The AR view's exports: what the photo shows now, as a PNG, a GIF, an AR GLB or a model-viewer page.

A mixin of :class:`creator_nb.widgets.ar.view.ARView`. Everything written comes from the scene:
the placements and their walks (``scene.ar``), the playing clip at the scene's time, and the pose
shown (one being edited by hand, else the clip's); the view adds only its toggles (occlusion,
shadows). Each refusal is said in the status line, and nothing is written then.
"""
from __future__ import annotations

import base64
import html
from pathlib import Path

from creator_nb.errors import CreatorError, PhotoARError

__all__ = ["Exports", "EXPORT_CHOICES"]

#: The export menu: label -> (method, file or folder name, MIME type of the download link or None).
EXPORT_CHOICES = {
    "Picture (PNG)": ("export_png", "in_a_photo.png", "image/png"),
    "Walk (GIF)": ("export_gif", "in_a_photo.gif", "image/gif"),
    "AR model (GLB)": ("export_glb", "in_a_photo.glb", "model/gltf-binary"),
    "Page for phones (model-viewer)": ("export_model_viewer", "in_a_photo_page", None),
}
#: Files up to this size get a download link in the status line (Voila: the file is on the server).
DOWNLOAD_LINK_BYTES = 20 << 20


class Exports:
    """Exports of the AR view (needs ``scene``, ``ar``, ``status``, ``occlusion``, ``shadows``)."""

    def _export_row(self):
        """The export menu and its button (``export_kind``, ``export_button``)."""
        import ipywidgets as W
        self.export_kind = W.Dropdown(options=list(EXPORT_CHOICES), value="Picture (PNG)", description="Export",
                                      tooltip="What to write: the photo with the models, the walk as a GIF, the AR "
                                              "model for a phone (GLB, every clip), or a page that shows it",
                                      layout=W.Layout(width="300px"))
        self.export_button = W.Button(description="Export", icon="download", tooltip="Write the chosen export")
        self.export_button.on_click(lambda b: self.export_chosen())
        self.export_kind.add_class("creator-ar-export-kind")
        self.export_button.add_class("creator-ar-export")
        return W.HBox([self.export_kind, self.export_button], layout=W.Layout(flex_flow="row wrap"))

    def export_chosen(self, choice=None, path=None):
        """The *Export* button: write what the export menu names (:data:`EXPORT_CHOICES`) to ``path``
        (default its name in the current folder) and offer a file for download in the status line;
        returns the path written, or None with the reason in the status line."""
        choice = self.export_kind.value if choice is None else choice
        if choice not in EXPORT_CHOICES:
            self._say_error(PhotoARError(f"There is no export {choice!r}.", hint=f"Choose one of {list(EXPORT_CHOICES)}."))
            return None
        method, name, mime = EXPORT_CHOICES[choice]
        out = getattr(self, method)(Path(name if path is None else path))
        if out is None:
            return None
        out = Path(out)
        link = ""
        if mime is not None and out.is_file() and out.stat().st_size <= DOWNLOAD_LINK_BYTES:
            data = base64.b64encode(out.read_bytes()).decode("ascii")
            link = (f" <a download='{html.escape(out.name)}' href='data:{mime};base64,{data}' "
                    "class='creator-download'>Download it</a>.")
        self.status.value = (f"Exported {html.escape(str(out))}"
                             + (" (serve its folder over HTTP and open index.html)" if mime is None else "") + f".{link}")
        return out

    def export_model_viewer(self, folder, **options):
        """Write the placed models, walking their walks, as an AR GLB and an offline model-viewer page
        (:func:`creator_nb.pipelines.ar.export.export_model_viewer`); returns the page's path, or None
        with the reason in the status line."""
        from creator_nb.pipelines.ar.export import export_model_viewer

        from creator_nb.pipelines.ar.clips import placement_shapes
        page = self._export(lambda: export_model_viewer(self._need_ar(), self.scene.models, folder,
                                                       instance_shapes=placement_shapes(self.scene),
                                                       **self._shown_now(), **options))
        if page is not None:
            self.status.value = f"Exported {page.parent}: serve it over HTTP and open index.html."
        return page

    def export_glb(self, path):
        """Write the placed models as shown now (posed, the playing clip and the walks as glTF
        animations) as an AR GLB (:func:`creator_nb.pipelines.ar.export.export_glb`); returns its path,
        or None with the reason in the status line."""
        from creator_nb.pipelines.ar.export import export_glb

        return self._export(lambda: export_glb(self._need_ar(), self.scene.models, path, **self._shown_now()))

    def _shown_now(self) -> dict:
        """What the photo shows, for the GLB exports: the playing clip, the scene's time, and each
        model's pose (the one being edited, else the clip's at that time or the model's own)."""
        from creator_nb.pipelines.animate.playback import active_clip
        from creator_nb.pipelines.ar.clips import placement_clip
        placements = self.ar.placements if self.ar is not None else []
        from creator_nb.model.clip import Clip
        return {"clip": active_clip(self.scene), "time": float(self.scene.current_time),
                "poses": [self.shown_pose(m) for m in self.scene.models],
                "clips": [placement_clip(self.scene, p) for p in placements],
                "more_clips": [c for c in self.scene.clips if isinstance(c, Clip)]}   # every clip, to pick from

    def export_png(self, path, **options):
        """Write the photo with the placed models as shown now (their pose at the scene's time;
        while the walks play, the walking ones where their walks put them at that time) as a PNG
        (:func:`creator_nb.pipelines.ar.export.export_png`); returns its path, or None with the
        reason in the status line."""
        from creator_nb.pipelines.ar.export import export_png

        walking = self.ar is not None and self.ar.walking
        opts = {"occlusion": self.occlusion.value, "shadows": self.shadows.value,
                "walk_time": float(self.scene.current_time) if walking else None, **options}
        from creator_nb.pipelines.ar.clips import placement_shapes
        return self._export(lambda: export_png(self._need_ar(), self.scene.models, path,
                                               shapes=[self.shown_vertices(m) for m in self.scene.models],
                                               instance_shapes=placement_shapes(self.scene), **opts))

    def export_gif(self, path, **options):
        """Write the walks as an animated GIF (:func:`creator_nb.pipelines.ar.walk.export_gif`), the
        models playing the scene's clip as they walk (a pose being edited stays as it is); returns
        its path, or None with the reason in the status line."""
        from creator_nb.pipelines.animate.playback import shown_vertices
        from creator_nb.pipelines.ar.walk import export_gif

        models = list(self.scene.models)

        def shapes(t):
            return [shown_vertices(self.scene, m, t, pose=m.pose if id(m) in self._edited else None)
                    for m in models]
        from creator_nb.pipelines.ar.clips import placement_shapes
        opts = {"occlusion": self.occlusion.value, "shadows": self.shadows.value, **options}
        return self._export(lambda: export_gif(self._need_ar(), models, None, path, shapes=shapes,
                                               instance_shapes=lambda t: placement_shapes(self.scene, t), **opts))

    def _export(self, write):
        """Run ``write()``; its result, said in the status line, or None with the reason there."""
        try:
            out = write()
        except CreatorError as exc:
            self._say_error(exc)
            return None
        self.status.value = f"Exported {out}."
        return out

    def _need_ar(self):
        if self.ar is None:
            raise PhotoARError("There is no photo with a plane yet.", hint="Load a photo first.")
        return self.ar
