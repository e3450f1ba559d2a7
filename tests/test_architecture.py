"""The architecture's rules, as tests: the import-linter contracts and no import cycles.

The contracts live in ``pyproject.toml`` (``[tool.importlinter]``); ``make test`` runs
``lint-imports`` first, and each contract is a test here too, so a wrong arrow shows in
the test results with import-linter's own report. Cycles are checked with grimp (the
graph library import-linter is built on) over every module and every package's children.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

grimp = pytest.importorskip("grimp", reason="import-linter (the test extra) is not installed")
cli = pytest.importorskip("importlinter.cli", reason="import-linter (the test extra) is not installed")

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    tomllib = pytest.importorskip("tomli", reason="reading pyproject.toml needs tomli before Python 3.11")

REPO = Path(__file__).resolve().parents[1]
CONFIG = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["importlinter"]
CONTRACT_IDS = [contract["id"] for contract in CONFIG["contracts"]]


@pytest.fixture(autouse=True)
def logging_as_it_was():
    """import-linter's command configures logging (it disables the loggers that exist); put every
    logger back as it was, so later tests still see the package's log records."""
    import logging
    loggers = [logging.getLogger(), *(lg for lg in logging.root.manager.loggerDict.values()
                                      if isinstance(lg, logging.Logger))]
    state = [(lg, lg.disabled, lg.level, list(lg.handlers), lg.propagate) for lg in loggers]
    disable = logging.root.manager.disable
    yield
    for lg, disabled, level, handlers, propagate in state:
        lg.disabled, lg.level, lg.handlers, lg.propagate = disabled, level, handlers, propagate
    for lg in logging.root.manager.loggerDict.values():
        if isinstance(lg, logging.Logger) and all(lg is not s[0] for s in state):
            lg.disabled = False
    logging.disable(disable)


@pytest.fixture(scope="module")
def graph():
    """The import graph of the package in this checkout (not an installed copy elsewhere)."""
    import creator_nb
    if Path(creator_nb.__file__).resolve().parents[1] != REPO:
        pytest.skip(f"creator_nb is imported from {creator_nb.__file__}, not from {REPO}")
    return grimp.build_graph("creator_nb", cache_dir=None)


@pytest.mark.parametrize("contract", CONTRACT_IDS)
def test_contract_is_kept(contract, graph, capsys, monkeypatch):
    monkeypatch.chdir(REPO)
    code = cli.lint_imports(config_filename=str(REPO / "pyproject.toml"), limit_to_contracts=(contract,),
                            no_cache=True)
    report = capsys.readouterr().out
    assert code == 0, f"import-linter contract {contract!r} is broken:\n{report}"


def test_a_broken_contract_fails(graph, tmp_path, capsys, monkeypatch):
    """The harness above can fail: a contract the package breaks today (the model imports
    algorithms, as it may) makes lint_imports return non-zero and name the import."""
    config = tmp_path / "broken.toml"
    config.write_text('[tool.importlinter]\nroot_package = "creator_nb"\n\n[[tool.importlinter.contracts]]\n'
                      'id = "broken"\nname = "model without algorithms"\ntype = "forbidden"\n'
                      'source_modules = ["creator_nb.model"]\nforbidden_modules = ["creator_nb.algorithms"]\n')
    monkeypatch.chdir(REPO)
    assert cli.lint_imports(config_filename=str(config), no_cache=True) == 1
    assert "creator_nb.model" in capsys.readouterr().out


def test_every_layer_of_the_package_is_named_in_a_contract(graph):
    """A new top-level package or module must be placed in the architecture, not slip past it."""
    named = set()
    for contract in CONFIG["contracts"]:
        for key in ("layers", "source_modules", "forbidden_modules"):
            for entry in contract.get(key, []):
                named.update(part.strip() for part in entry.split("|"))
    top = {m for m in graph.find_children("creator_nb")}
    assert top - named == set(), "place these in pyproject.toml's [tool.importlinter] contracts"


def private_imports(package_dir: Path, skip=("widgets",)) -> list[str]:
    """``file:line name`` for every private name (``_x``) imported from another module of the package.

    What a module needs from another is that module's public interface; files under the
    folders in ``skip`` are not read (the widgets are being rewritten).
    """
    import ast

    found = []
    for path in sorted(package_dir.rglob("*.py")):
        rel = path.relative_to(package_dir.parent)
        if rel.parts[1] in skip:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("creator_nb")):
                found += [f"{rel}:{node.lineno} {alias.name}" for alias in node.names
                          if alias.name.startswith("_") and not alias.name.startswith("__")]
    return found


def test_no_private_name_is_imported_across_modules():
    assert private_imports(REPO / "creator_nb") == []


def test_the_private_import_check_finds_one(tmp_path):
    pkg = tmp_path / "creator_nb"
    (pkg / "io").mkdir(parents=True)
    (pkg / "io" / "a.py").write_text("from creator_nb.io.b import _hidden, shown\nfrom .b import __all__\n")
    (pkg / "widgets").mkdir()
    (pkg / "widgets" / "v.py").write_text("from creator_nb.io.b import _skipped\n")
    assert private_imports(pkg) == ["creator_nb/io/a.py:1 _hidden"]


# -- cycles -----------------------------------------------------------------------------------
def strongly_connected(nodes, edges) -> list[list[str]]:
    """Groups of two or more nodes that reach each other (Tarjan), each sorted.

    Parameters
    ----------
    nodes : iterable of str
    edges : callable
        ``edges(node) -> iterable of str``, the nodes ``node`` imports.
    """
    index, low, stack, on_stack, groups = {}, {}, [], set(), []
    for root in sorted(nodes):
        if root in index:
            continue
        work = [(root, iter(sorted(edges(root))))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, successors = work[-1]
            for nxt in successors:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(sorted(edges(nxt)))))
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    group = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        group.append(member)
                        if member == node:
                            break
                    if len(group) > 1:
                        groups.append(sorted(group))
    return sorted(groups)


def module_cycles(g) -> list[list[str]]:
    """Modules of the package that import each other, directly or round a loop."""
    return strongly_connected(g.modules, g.find_modules_directly_imported_by)


def sibling_cycles(g) -> list[list[str]]:
    """Children of one package that import each other (a module of one imports a module of another)."""
    found = []
    for package in sorted(m for m in g.modules if g.find_children(m)):
        children = g.find_children(package)

        def edges(child, children=children):
            return [other for other in children if other != child
                    and g.direct_import_exists(importer=child, imported=other, as_packages=True)]
        found += strongly_connected(children, edges)
    return found


def test_no_module_imports_itself_round_a_loop(graph):
    assert module_cycles(graph) == []


def test_no_sibling_packages_import_each_other(graph):
    assert sibling_cycles(graph) == []


def _toy_graph(imports):
    g = grimp.ImportGraph()
    for importer, imported in imports:
        g.add_module(importer)
        g.add_module(imported)
        g.add_import(importer=importer, imported=imported)
    return g


def test_the_cycle_checks_find_a_cycle():
    """The checks above can fail: a loop of three modules, and two packages through their modules."""
    loop = _toy_graph([("p.a", "p.b"), ("p.b", "p.c"), ("p.c", "p.a"), ("p.a", "p.d")])
    assert module_cycles(loop) == [["p.a", "p.b", "p.c"]]
    packages = _toy_graph([("p", "p.x"), ("p", "p.y"), ("p.x", "p.x.m"), ("p.y", "p.y.n"),
                           ("p.x.m", "p.y.n"), ("p.y.n", "p.x"), ("p.x", "p.z")])
    assert module_cycles(packages) == [["p.x", "p.x.m", "p.y.n"]]
    assert ["p.x", "p.y"] in sibling_cycles(packages)
    assert module_cycles(_toy_graph([("p.a", "p.b"), ("p.b", "p.c")])) == []
