"""The scene model: every stored class, and nothing that runs a pipeline.

:class:`~creator_nb.model.scene.Scene` is the one observable source of truth; the widgets observe
it, the pipelines fill it, :mod:`creator_nb.io` and :mod:`creator_nb.model.archive` write it.
Which traits a scene file stores is declared once, by a tag on the trait
(:mod:`creator_nb.model.stored`).
"""
