"""The animation tools under the timeline: :mod:`~creator_nb.widgets.animate.panel` (two endpoints, a drawn path)."""
