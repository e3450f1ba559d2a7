"""The Sketch tab: :class:`~creator_nb.widgets.sketch.canvas.SketchCanvas`, drawing on the scene's strokes."""
