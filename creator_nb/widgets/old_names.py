"""Private names that files not yet rewritten still import from the widgets' old modules.

:mod:`creator_nb.moved` forwards ``creator_nb.widgets.viewport`` here too, so that
``from creator_nb.widgets.viewport import _texture`` keeps working until its importer uses
:func:`creator_nb.widgets.three.model_texture`. New code never imports from this module.
"""
from creator_nb.widgets.three import model_texture as _texture  # noqa: F401

__all__: list[str] = []
