"""The widgets' imports keep the layering: no algorithms, no private names of other modules."""
import ast
from pathlib import Path

import pytest

import creator_nb.widgets

WIDGETS = Path(creator_nb.widgets.__file__).parent
#: Modules still being rewritten; they import algorithms and old module names until then.
NOT_YET: set = set()   # every widget module follows the rules
MODULES = sorted(p for p in WIDGETS.rglob("*.py") if p.name not in NOT_YET or p.parent != WIDGETS)


def _imports(path):
    """``(module, names)`` of every ``import`` / ``from ... import`` in ``path`` (functions' too)."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            yield node.module, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, []


def test_the_widget_modules_are_found():
    names = {p.relative_to(WIDGETS).as_posix() for p in MODULES}
    assert {"app.py", "three.py", "view/viewport.py", "view/drag.py", "view/rig_view.py"} <= names


@pytest.mark.parametrize("path", MODULES, ids=lambda p: p.relative_to(WIDGETS).as_posix())
def test_widgets_import_no_algorithms_and_no_private_names(path):
    for module, names in _imports(path):
        assert not module.startswith("creator_nb.algorithms"), f"{path.name} imports {module}"
        if module.startswith("creator_nb."):
            private = [n for n in names if n.startswith("_") and n != "__future__"]
            assert not private, f"{path.name} imports private {private} from {module}"


@pytest.mark.parametrize("path", MODULES, ids=lambda p: p.relative_to(WIDGETS).as_posix())
def test_widgets_import_their_neighbours_by_their_new_names(path):
    moved = {"creator_nb.widgets." + old for old in ("viewport", "drag", "gizmo", "pointer", "lasso_tool",
                                                     "rig_view", "rig_panel", "sphere_linker", "photo_panel",
                                                     "region_picker", "animate_panel", "sketch_canvas")}
    for module, _ in _imports(path):
        assert module not in moved, f"{path.name} imports the old module name {module}"
