#!/usr/bin/env python3
"""Writes the type stubs of the package rotblend, native/python/rotblend/{_core,__init__}.pyi, from
the signatures pybind11 puts first in each docstring (and, for the functions that also take scipy's
Rotation, rotblend._rotations.ROTATIONS):
  PYTHONPATH=build/python python3 scripts/stubs.py [OUT_DIR]
tests/python/test_package.py checks the stubs against the module (names, kinds, parameters)."""
import inspect
import os
import re
import sys

TYPES = [  # pybind11's names (2.10 to 3.x) -> the stubs' names
    (r"numpy\.ndarray\[numpy\.float64\]", "NDArray[np.float64]"),
    (r"numpy\.ndarray\[bool\]", "NDArray[np.bool_]"),
    (r"numpy\.typing\.NDArray\[numpy\.float64\]", "NDArray[np.float64]"),
    (r"numpy\.typing\.NDArray\[numpy\.bool\]", "NDArray[np.bool_]"),
    (r"\b(typing\.)?Any\b", "Any"),
    (r"\bhandle\b", "ArrayLike"),
    (r"\bobject\b", "Any"),
    (r"rotblend\.(_core\.)?", ""),
]
SIGNATURE = re.compile(r"^(\w+)\((.*)\)( -> (.+))?$")


def typed(t):
    for pattern, name in TYPES:
        t = re.sub(pattern, name, t)
    return t


def split_args(text):
    """'a: int, b: tuple[int, int] = (1, 2)' -> ['a: int', 'b: tuple[int, int] = (1, 2)']"""
    out, depth, cur = [], 0, ""
    for ch in text:
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            out.append(cur.strip())
            cur = ""
        else:
            cur += ch
    return out + ([cur.strip()] if cur.strip() else [])


def parameters(doc):
    """[(name, type, default or None)] and the return type, off the docstring's first line."""
    m = SIGNATURE.match(doc.splitlines()[0])
    if not m:
        raise SystemExit(f"stubs: no pybind11 signature in {doc.splitlines()[0]!r}")
    params = []
    for a in split_args(m.group(2)):
        if a in ("*", "/"):
            params.append((a, None, None))
            continue
        name, _, rest = a.partition(":")
        kind, _, default = rest.partition("=")
        params.append((name.strip(), typed(kind.strip()), default.strip() or None))
    return m.group(1), params, typed(m.group(4) or "None")


def def_line(name, params, returns, indent="", extra=()):
    parts, seen_required = list(reversed(extra)), False
    for p, kind, default in reversed(params):  # a default before a required one cannot be stubbed
        if p in ("*", "/"):
            parts.append(p)
            continue
        if default is None:
            seen_required = True
        d = " = ..." if default is not None and not seen_required else ""
        parts.append(f"{p}: {kind}{d}" if kind else p)
    return f"{indent}def {name}({', '.join(reversed(parts))}) -> {returns}: ..."


def stubs(module):
    lines = ['"""Type stubs of rotblend._core, written by scripts/stubs.py from the module\'s own signatures."""',
             "from typing import Any", "", "import numpy as np", "from numpy.typing import ArrayLike, NDArray", "",
             "__version__: str", ""]
    names = sorted(n for n in dir(module) if not n.startswith("_"))
    for n in names:
        o = getattr(module, n)
        if inspect.isclass(o) and issubclass(o, BaseException):
            lines += [f"class {n}({o.__mro__[1].__name__}): ...", ""]
        elif inspect.isclass(o):
            lines += ["", f"class {n}:"]
            for mname in sorted(m for m in vars(o) if not m.startswith("_")):
                member = vars(o)[mname]
                if isinstance(member, property):  # read-only: its getter's "(arg0: ...) -> type"
                    _, _, returns = parameters(mname + member.fget.__doc__)
                    lines += ["    @property", f"    def {mname}(self) -> {returns}: ..."]
                    continue
                _, params, returns = parameters(getattr(o, mname).__doc__)
                lines.append(def_line(mname, params, returns, "    "))
            lines.append("")
        elif callable(o):
            _, params, returns = parameters(o.__doc__)
            lines.append(def_line(n, params, returns))
        elif isinstance(o, tuple):
            lines.append(f"{n}: tuple[str, ...]")
        else:
            lines.append(f"{n}: {type(o).__name__}")
    return "\n".join(lines) + "\n"


def package_stubs(module, rotations):
    """The package's: the module's names, and the functions that take scipy's Rotation as well."""
    lines = ['"""Type stubs of the package rotblend, written by scripts/stubs.py: the names of rotblend._core, and',
             'those that also take scipy\'s Rotation and scalar_first (rotblend._rotations)."""',
             "from typing import Any", "", "import numpy as np", "from numpy.typing import ArrayLike, NDArray",
             "from scipy.spatial.transform import Rotation", "", "from ._core import *  # noqa: F403", "",
             "__version__: str", ""]
    for n in sorted(rotations):
        quats, gives = rotations[n]
        _, params, returns = parameters(getattr(module, n).__doc__)
        params = [(p, "ArrayLike | Rotation" if p in quats else kind, d) for p, kind, d in params]
        if gives:
            returns = f"{returns} | Rotation" if quats else returns
        star = () if any(p == "*" for p, _, _ in params) else ("*",)  # one "*" only: after it, keywords
        lines.append(def_line(n, params, returns, extra=(*star, "scalar_first: bool = ...")))
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    from rotblend import _core, _rotations
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "native", "python", "rotblend")
    for name, text in (("_core.pyi", stubs(_core)), ("__init__.pyi", package_stubs(_core, _rotations.ROTATIONS))):
        with open(os.path.join(out, name), "w") as f:
            f.write(text)
        print(f"stubs: wrote {os.path.join(out, name)}")
