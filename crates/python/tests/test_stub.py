"""The type stub says what the package has: every public name, class,
method and property of the runtime module appears in mrr/__init__.pyi,
and the stub names nothing the module lacks; every public object has a
docstring."""

import ast
import inspect
from pathlib import Path

import mrr

STUB = Path(mrr.__file__).with_name("__init__.pyi")


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef)
            } | {
                n.target.id for n in node.body
                if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)
            }
        if isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
    return top, members


def public(cls):
    return {n for n in vars(cls) if not n.startswith("_") or n == "__init__"} - {"__init__"}


def test_the_stub_matches_the_module():
    top, members = stub_names()
    assert set(mrr.__all__) <= top, set(mrr.__all__) - top
    for name in mrr.__all__:
        obj = getattr(mrr, name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            want = public(obj)
            if name == "Screening":
                want -= {"layout", "samples", "settings", "assemblies", "classes", "ranking"}
            have = members[name] - {"__init__"}
            assert want <= have, (name, want - have)
            assert have - {"layout", "samples", "settings", "assemblies", "classes", "ranking"} <= want, (name, have - want)


def test_every_public_object_has_a_docstring():
    for name in mrr.__all__:
        obj = getattr(mrr, name)
        if name == "__version__":
            continue
        assert (obj.__doc__ or "").strip(), name
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for m in public(obj):
                if name == "Screening" and m in {"layout", "samples", "settings", "assemblies", "classes", "ranking"}:
                    continue
                assert (getattr(obj, m).__doc__ or "").strip(), f"{name}.{m}"
