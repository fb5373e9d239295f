"""The type stub lists exactly the public names of the extension module."""

import ast
from pathlib import Path

import pedtrack_cpp
from pedtrack_cpp import _core


def stub_names():
    stub = Path(pedtrack_cpp.__file__).with_name("_core.pyi")
    tree = ast.parse(stub.read_text())
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return names


def test_stub_matches_the_module():
    public = {n for n in dir(_core) if not n.startswith("_")}
    stubbed = {n for n in stub_names() if not n.startswith("_")}
    assert stubbed == public


def test_package_exports_every_public_name():
    public = {n for n in dir(_core) if not n.startswith("_")}
    assert public <= set(pedtrack_cpp.__all__)
    assert (Path(pedtrack_cpp.__file__).with_name("py.typed")).exists()
