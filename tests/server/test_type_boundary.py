"""The server knows stimulus types only through the registry (issue 14): no ``isinstance``
(or ``issubclass``) against a spec or world class, and no ``getattr``/``hasattr`` probe of a spec's or
world's attributes. What a trial offers is a typed accessor of ``TrialSpec`` or ``World``;
what one trial's result gives later ones is its type's session hooks
(``stimuli.types.session``)."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

from stimuli.specs.base import SpecModel, TrialSpec

SERVER = Path(__file__).resolve().parents[2] / "server"

#: (file, the probed object as written): each reads something that is neither a spec nor a
#: world, and says what.
GETATTR_ALLOWED: dict[tuple[str, str], str] = {
    ("cli.py", "args"): "argparse's namespace (subcommands without --database)",
    ("services/export.py", "s"): "a session row's columns, named in EXTERNAL_COLUMNS",
    ("services/live/step_rows.py", "_json_encoder"): "the stdlib json's C encoder, if built",
    ("persistence/bridged.py", "awaitable"): "a coroutine's close, for one nobody awaits",
    ("persistence/direct.py", "self._connections"): "a thread-local connection",
    ("bot_retry.py", "self"): "the retry policy's own dataclass fields",
    ("core/lint.py", "model"): "legacy_paths of any pydantic model the linter walks",
    ("core/json_text.py", "value"): "a JSON container's repeated keys",
    ("routes/files.py", "app"): "the app's state",
    ("routes/files.py", "getattr(app, 'state', None)"): "the app state's settings",
}


def _files() -> list[tuple[str, ast.Module]]:
    return [
        (path.relative_to(SERVER).as_posix(), ast.parse(path.read_text(), str(path)))
        for path in sorted(SERVER.rglob("*.py"))
    ]


def _stimuli_names(tree: ast.Module) -> dict[str, object]:
    """Every name the module imports from ``stimuli``, resolved."""
    found: dict[str, object] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("stimuli"):
            module = importlib.import_module(str(node.module))
            for alias in node.names:
                found[alias.asname or alias.name] = getattr(module, alias.name, None)
    return found


def _names(node: ast.expr) -> list[str]:
    """The class names of an isinstance target (``A``, ``(A, B)``, ``A | B``)."""
    if isinstance(node, ast.Name):
        return [node.id]
    if isinstance(node, ast.Tuple):
        return [name for element in node.elts for name in _names(element)]
    if isinstance(node, ast.BinOp):
        return _names(node.left) + _names(node.right)
    return []


def _calls(tree: ast.Module, *functions: str) -> list[ast.Call]:
    return [
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and isinstance(node.func, ast.Name)
        and node.func.id in functions
        and len(node.args) >= 2
    ]


def _names_a_type(cls: object) -> bool:
    """A spec class or a world class of some stimulus type (not the bases every type's is)."""
    if not isinstance(cls, type):
        return False
    if issubclass(cls, SpecModel):
        return cls is not TrialSpec
    return cls.__module__.startswith("stimuli.worlds.") and cls.__module__ != "stimuli.worlds.base"


def test_the_server_tests_no_spec_or_world_class() -> None:
    found = []
    for path, tree in _files():
        imported = _stimuli_names(tree)
        for call in _calls(tree, "isinstance", "issubclass"):
            for name in _names(call.args[1]):
                if _names_a_type(imported.get(name)):
                    found.append(f"server/{path}:{call.lineno} {ast.unparse(call)}")
    assert found == []


def test_the_server_probes_no_attribute_of_a_spec_or_world() -> None:
    found, used = [], set()
    for path, tree in _files():
        for call in _calls(tree, "getattr", "hasattr"):
            key = (path, ast.unparse(call.args[0]))
            if key in GETATTR_ALLOWED:
                used.add(key)
            else:
                found.append(f"server/{path}:{call.lineno} {ast.unparse(call)}")
    assert found == []
    assert used == set(GETATTR_ALLOWED), "an allowed probe is gone: drop it from the list"


def test_the_server_names_no_stimulus_type() -> None:
    """No ``"grid-world"`` in server code: what a type does is its plugin's. Migrations are
    history: they name the types the tables held when they ran."""
    from stimuli.registry import PLUGINS

    found = [
        f"server/{path}:{node.lineno} {node.value!r}"
        for path, tree in _files()
        if not path.startswith("migrations/")
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value in PLUGINS
    ]
    assert found == []
