"""The type stubs name exactly the extension's public names, so that an added binding gets its stub."""

import ast
import pathlib

import pose6d._pose6d as ext

STUB = pathlib.Path(__file__).resolve().parents[1] / "pose6d" / "_pose6d.pyi"


def _stub_names():
    tree = ast.parse(STUB.read_text())
    names = set()
    for node in tree.body:  # module level only: classes and functions, annotated or assigned names
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return {n for n in names if not n.startswith("_")}


# The stub's own aliases of numpy types (F64 = NDArray[float64], ...), not names of the module.
STUB_ALIASES = {"F64", "F32", "U8", "U16", "U32"}


def test_every_public_name_has_a_stub():
    public = {n for n in dir(ext) if not n.startswith("_")}
    missing = public - _stub_names()
    assert not missing, f"{STUB.name} lacks {sorted(missing)}"


def test_every_stub_names_something_the_module_has():
    extra = _stub_names() - STUB_ALIASES - set(dir(ext))
    assert not extra, f"{STUB.name} names {sorted(extra)}, which pose6d._pose6d lacks"
