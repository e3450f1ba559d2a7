"""The From-photo tab: :mod:`~creator_nb.widgets.photo.panel` (upload, regions, merge by dragging) and
:mod:`~creator_nb.widgets.photo.region_picker` (merge by clicking the regions' models in the 3-D view)."""
