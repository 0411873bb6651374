"""The package rotblend as Python users import it: every name of the compiled module rotblend._core,
and type stubs (_core.pyi and __init__.pyi, shipped with py.typed) that say what the module takes:
the same names, kinds and parameters, read off the module's own signatures."""
import ast
import os
import sys

import pytest

import rotblend
from rotblend import _core
from rotblend._rotations import ROTATIONS

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import stubs  # noqa: E402  scripts/stubs.py, which reads pybind11's signatures

PACKAGE = os.path.dirname(rotblend.__file__)
PUBLIC = sorted(n for n in dir(_core) if not n.startswith("_"))


def stub_tree(name="_core.pyi"):
    with open(os.path.join(PACKAGE, name)) as f:
        return ast.parse(f.read())


def stub_defs(body):
    return {n.name: n for n in body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}


def test_the_package_gives_every_name_of_the_compiled_module():
    assert rotblend.__all__ == PUBLIC and len(PUBLIC) > 40
    for n in PUBLIC:  # those taking scipy's rotations too wrap the module's own
        assert getattr(getattr(rotblend, n), "__wrapped__", getattr(rotblend, n)) is getattr(_core, n), n
    assert set(ROTATIONS) <= set(PUBLIC) and all(getattr(rotblend, n) is not getattr(_core, n) for n in ROTATIONS)
    assert rotblend.__version__ == _core.__version__ and rotblend.__version__.count(".") == 2
    assert os.path.exists(os.path.join(PACKAGE, "py.typed"))


def test_the_stubs_name_what_the_module_has_and_nothing_else():
    tree = stub_tree()
    stubbed = set(stub_defs(tree.body)) | {n.target.id for n in tree.body if isinstance(n, ast.AnnAssign)}
    assert stubbed - {"__version__"} == set(PUBLIC)


def signature(node):
    a = node.args
    names = [x.arg for x in a.posonlyargs + a.args] + [x.arg for x in a.kwonlyargs]
    return names, len(a.defaults) + sum(d is not None for d in a.kw_defaults)


@pytest.mark.parametrize("name", [n for n in PUBLIC if callable(getattr(_core, n))
                                  and not isinstance(getattr(_core, n), type)])
def test_each_function_stub_takes_the_modules_parameters(name):
    node = stub_defs(stub_tree().body)[name]
    _, params, _ = stubs.parameters(getattr(_core, name).__doc__)
    names, defaults = signature(node)
    assert names == [p for p, _, _ in params if p not in ("*", "/")]
    # a stub gives a default only where the module has one (none before a required parameter)
    assert defaults <= sum(d is not None for _, _, d in params)


def test_the_package_stubs_give_the_rotation_taking_functions_scalar_first():
    tree = stub_tree("__init__.pyi")
    assert any(isinstance(n, ast.ImportFrom) and n.module == "_core" and n.names[0].name == "*" for n in tree.body)
    defs = stub_defs(tree.body)
    assert set(defs) == set(ROTATIONS)
    for name, node in defs.items():
        _, params, _ = stubs.parameters(getattr(_core, name).__doc__)
        names = [p for p, _, _ in params]
        star = names.index("*") if "*" in names else len(names)  # the module's own keyword-only ones, then ours
        assert [a.arg for a in node.args.args] == names[:star]
        assert [a.arg for a in node.args.kwonlyargs] == names[star + 1:] + ["scalar_first"]
        for a in node.args.args + node.args.kwonlyargs:
            assert ("Rotation" in ast.unparse(a.annotation)) == (a.arg in ROTATIONS[name][0]), (name, a.arg)


def test_the_classes_stubs_list_their_methods_and_bases():
    defs = stub_defs(stub_tree().body)
    for n in PUBLIC:
        o = getattr(_core, n)
        if isinstance(o, type):
            node = defs[n]
            if issubclass(o, BaseException):
                assert [b.id for b in node.bases] == [o.__mro__[1].__name__]
            else:
                methods = {m.name for m in node.body if isinstance(m, ast.FunctionDef)}
                assert methods == {m for m in vars(o) if not m.startswith("_")}


def test_bad_input_is_a_value_error_named_by_the_package():
    with pytest.raises(rotblend.InputError, match="key_quats"):
        rotblend.resample([0.0, 1.0], [[1.0, 0.0, 0.0]], [0.5])
    assert issubclass(rotblend.InputError, ValueError)
