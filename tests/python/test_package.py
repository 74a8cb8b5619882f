"""The package as built and installed: the .pyi stubs list the same public
names as each submodule and class, every public function is documented, and
`cmake --install` gives an importable package."""

import ast
import inspect
import os
import subprocess
import sys

import pytest

import microscatter as ms

SUBMODULES = ["spectral", "mie", "microgeom", "brdf", "bsdf"]
ALIASES = {"IorLike"}  # type aliases that exist only in the stubs


def _stub(name):
    path = os.path.join(os.path.dirname(ms.__file__), f"{name}.pyi")
    with open(path, encoding="utf-8") as f:
        return ast.parse(f.read())


def _members(node):
    names = set()
    for item in node.body:
        if isinstance(item, (ast.FunctionDef, ast.ClassDef)):
            names.add(item.name)
        elif isinstance(item, ast.AnnAssign):
            names.add(item.target.id)
        elif isinstance(item, ast.Assign):
            names.update(t.id for t in item.targets)
    return {n for n in names if not n.startswith("_")}


@pytest.mark.parametrize("name", SUBMODULES)
def test_stub_lists_the_module(name):
    module = getattr(ms, name)
    tree = _stub(name)
    assert _members(tree) - ALIASES == set(module.__all__)
    for item in tree.body:
        if isinstance(item, ast.ClassDef):
            cls = getattr(module, item.name)
            if issubclass(cls, Warning):
                continue
            public = {a for a in dir(cls) if not a.startswith("_")}
            assert _members(item) == public, item.name


def test_top_level_stub():
    assert _members(_stub("__init__")) == {n for n in ms.__all__ if not n.startswith("_")} - {
        "spectral", "mie", "microgeom", "brdf", "bsdf"}


@pytest.mark.parametrize("name", SUBMODULES)
def test_every_public_function_has_a_docstring(name):
    module = getattr(ms, name)
    for attr in module.__all__:
        obj = getattr(module, attr)
        if callable(obj):
            # pybind11 writes the signature first; the text after it must exist.
            doc = inspect.getdoc(obj) or ""
            text = [l for l in doc.splitlines() if l.strip() and not l.startswith(attr + "(")
                    and not l.startswith("Overloaded function")]
            assert text, f"{name}.{attr} has no docstring"


def test_cmake_install_gives_an_importable_package(tmp_path):
    build = os.environ.get("MICROSCATTER_BUILD")
    cmake = os.environ.get("CMAKE_COMMAND", "cmake")
    if not build:
        pytest.skip("MICROSCATTER_BUILD is not set (run the tests through ctest)")
    subprocess.run([cmake, "--install", build, "--component", "python", "--prefix",
                    str(tmp_path)], check=True, capture_output=True)
    site = [p for p in tmp_path.glob("lib/python3*/*-packages")]
    assert len(site) == 1 and (site[0] / "microscatter" / "mie.pyi").exists()
    env = dict(os.environ, PYTHONPATH=str(site[0]))
    code = ("import microscatter as ms; print(ms.__file__); "
            "print(float(ms.mie.efficiencies(1.5, 2.0)['qext']).hex())")
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True,
                         capture_output=True, text=True, cwd=tmp_path).stdout.split()
    assert out[0].startswith(str(site[0]))
    assert float.fromhex(out[1]) == ms.mie.efficiencies(1.5, 2.0)["qext"]
