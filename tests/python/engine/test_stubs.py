"""vkrot/_core.pyi names what the extension has: every public function, class and method of
vkrot._core has a stub with its parameters, and every stub names something that exists."""

import ast
import inspect
import os

import pytest

import vkrot
from vkrot import _core

STUBS = os.path.join(os.path.dirname(vkrot.__file__), "_core.pyi")


def stub_tree():
    with open(STUBS) as f:
        return ast.parse(f.read())


def functions(body):
    return {n.name: n for n in body if isinstance(n, ast.FunctionDef)}


def params(fn):
    a = fn.args
    return [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]


def public(names):
    return {n for n in names if not (n.startswith("__") and n.endswith("__"))}


def test_the_stubs_are_installed_next_to_the_extension():
    assert os.path.isfile(STUBS)
    assert os.path.isfile(os.path.join(os.path.dirname(STUBS), "py.typed"))


def test_module_level_names_match():
    tree = stub_tree()
    stubbed = set(functions(tree.body)) | {n.name for n in tree.body if isinstance(n, ast.ClassDef)}
    real = {n for n in dir(_core) if not n.startswith("__")
            and (callable(getattr(_core, n)) or inspect.isclass(getattr(_core, n)))}
    assert stubbed == real, (sorted(stubbed - real), sorted(real - stubbed))


@pytest.mark.parametrize("cls", ["Engine", "Future"])
def test_class_members_match(cls):
    node = next(n for n in stub_tree().body if isinstance(n, ast.ClassDef) and n.name == cls)
    stubbed = public(functions(node.body))
    real = public(n for n in vars(getattr(_core, cls)) if not n.startswith("_pybind11"))
    assert stubbed == real, (sorted(stubbed - real), sorted(real - stubbed))


def test_file_function_parameters_match_what_files_py_passes():
    fns = functions(stub_tree().body)
    assert params(fns["_transform_file"]) == ["engine", "src", "dst", "rigid", "center",
                                              "centroid", "deskew", "check", "progress", "format"]
    assert params(fns["read_points"]) == ["path"]
    assert params(fns["_write_points"]) == ["path", "points", "properties", "format"]
    # The extension's own argument names (pybind11 keyword names) are the same.
    for name in ("_transform_file", "read_points", "_write_points"):
        doc = getattr(_core, name).__doc__
        assert doc and doc.startswith(name + "("), doc
        for p in params(fns[name]):
            assert f"{p}:" in doc.splitlines()[0], (name, p, doc.splitlines()[0])
