"""The public API as shipped: the type stub lists exactly what the extension module
has, every public name carries a docstring, the stubs are installed with the package,
and the long calls release the GIL."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import iterdig
from iterdig import _iterdig
from conftest import DATA, gil_pauses

STUB = Path(iterdig.__file__).with_name("_iterdig.pyi")


def _stub_names() -> tuple[set[str], dict[str, set[str]]]:
    """Module-level names of the stub and, per class, its members (defs and properties)."""
    tree = ast.parse(STUB.read_text())
    top: set[str] = set()
    classes: dict[str, set[str]] = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top.add(node.name)
            classes[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        elif isinstance(node, ast.FunctionDef):
            top.add(node.name)
    return top, classes


def _public(obj) -> set[str]:
    return {n for n in dir(obj) if not n.startswith("_")}


# Members every Python object has (inherited from `object` or, for the exception,
# from BaseException); the stub states only what iterdig adds.
_INHERITED = _public(object) | _public(RuntimeError)


def test_stub_lists_every_runtime_name():
    # Both ways: a name the module has but the stub lacks is invisible to type checkers;
    # a name the stub has but the module lacks is a stale promise.
    top, classes = _stub_names()
    runtime = {n for n in dir(_iterdig) if not n.startswith("__")} - {"Controller"}
    assert runtime == top - {"Controller"}, (runtime ^ top)
    for name, members in classes.items():
        cls = getattr(_iterdig, name)
        have = _public(cls) - _INHERITED
        assert have == {m for m in members if not m.startswith("_")}, (name, have ^ members)
        for dunder in (m for m in members if m.startswith("__")):
            assert hasattr(cls, dunder), (name, dunder)


def test_every_public_name_has_a_docstring():
    missing = []
    for name in iterdig.__all__:
        obj = getattr(iterdig, name)
        if not (obj.__doc__ or "").strip():
            missing.append(name)
        if inspect.isclass(obj):
            for m in _public(obj) - _INHERITED:
                if not (getattr(obj, m).__doc__ or "").strip():
                    missing.append(f"{name}.{m}")
    assert not missing, missing


def test_stubs_are_installed():
    # `pip install ./python` ships the stub and the PEP 561 marker next to the module.
    pkg = Path(iterdig.__file__).parent
    assert (pkg / "py.typed").is_file() and STUB.is_file()


def test_replay_releases_the_gil():
    # While a thread is inside replay (Rust controllers), the main thread keeps running
    # Python: the longest pause it sees is far shorter than the call (with the GIL held
    # it would be the whole call), as test_session.py checks for run_passes.
    pause, call = gil_pauses(lambda: iterdig.replay(DATA / "cut_A.csv", controllers=["ct", "dlc"]))
    assert call > 0.05, "the call is too short to tell"
    assert pause < 0.5 * call, (pause, call)


# Where docs/python.md documents each class: the `### ` section whose heading names it
# (PassRecord is documented with Controller, PassResult with ReplaySession, ReplayResult
# with replay; SimulationError in the Errors table).
_DOC_SECTION = {
    "Machine": "### `iterdig.Machine`",
    "Dataset": "### `iterdig.Dataset`",
    "ReplayResult": "### `iterdig.replay`",
    "Controller": "### `iterdig.Controller`",
    "PassRecord": "### `iterdig.Controller`",
    "ReplaySession": "### `iterdig.ReplaySession`",
    "PassResult": "### `iterdig.ReplaySession`",
    "SimulationError": "## Errors",
}


def _doc_section(doc: str, heading: str) -> str:
    start = doc.index(heading)
    level = heading.split(" ")[0] + " "
    rest = doc[start + len(heading) :]
    ends = [i for i in (rest.find("\n" + level), rest.find("\n## ")) if i >= 0]
    return rest[: min(ends)] if ends else rest


def test_docs_document_every_public_name(repo):
    # The contract: docs/python.md documents every name of the API. Each member
    # of a class must appear in a code span of that class's section.
    import re

    import iterdig.gym

    doc = (repo / "docs" / "python.md").read_text()
    missing = []
    for name in iterdig.__all__:
        obj = getattr(iterdig, name)
        if not inspect.isclass(obj):
            if f"iterdig.{name}(" not in doc:
                missing.append(f"iterdig.{name}")
            continue
        section = _doc_section(doc, _DOC_SECTION[name])
        # Fenced code blocks count whole; inline code spans after them.
        fence = re.compile(r"```.*?```", re.S)
        spans = " ".join(fence.findall(section) + re.findall(r"`([^`]+)`", fence.sub("", section)))
        for m in sorted({name} | (_public(obj) - _INHERITED)):
            if not re.search(rf"\b{re.escape(m)}\b", spans):
                missing.append(f"{name}.{m}")
    gym = _doc_section(doc, "### `iterdig.gym`")
    for m in iterdig.gym.__all__:
        if m not in gym:
            missing.append(f"iterdig.gym.{m}")
    assert not missing, missing
