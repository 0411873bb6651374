#!/usr/bin/env python3
"""Packs the package rotblend and one built compiled module into a wheel, named by that module's
Python: the wheels the extension zip bundles for Blender 4.2+ (cmake/StageAddon.cmake), one per
Python of the build. Name, summary, licence, dependencies and the Python range come from
pyproject.toml, so that these wheels say what `pip install .` says; the version is CMake's.
  scripts/wheel.py OUT_DIR VERSION MODULE.so PACKAGE_FILE...
The platform tag is linux_x86_64 (a local build); auditwheel gives the manylinux one
(scripts/package.sh)."""
import base64
import hashlib
import os
import re
import sys
import tomllib
import zipfile

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def metadata(version):
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as f:
        p = tomllib.load(f)["project"]
    lines = ["Metadata-Version: 2.1", f"Name: {p['name']}", f"Version: {version}", f"Summary: {p['description']}",
             f"License: {p['license']['text']}", f"Requires-Python: {p['requires-python']}"]
    lines += [f"Classifier: {c}" for c in p.get("classifiers", [])]
    lines += [f"Requires-Dist: {d}" for d in p.get("dependencies", [])]
    return "\n".join(lines) + "\n"


def tag_of(module):
    m = re.match(r"_core\.cpython-3(\d+)-x86_64-linux-gnu\.so$", os.path.basename(module))
    if not m:
        raise SystemExit(f"wheel: {module} is no _core.cpython-3N-x86_64-linux-gnu.so")
    return f"cp3{m.group(1)}-cp3{m.group(1)}-linux_x86_64"


def record_line(name, data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}"


def pack(out_dir, version, module, package_files):
    tag = tag_of(module)
    dist = f"rotblend-{version}.dist-info"
    files = [(f"rotblend/{os.path.basename(p)}", open(p, "rb").read()) for p in sorted(package_files) + [module]]
    files += [(f"{dist}/METADATA", metadata(version).encode()),
              (f"{dist}/WHEEL", f"Wheel-Version: 1.0\nGenerator: rotblend scripts/wheel.py\nRoot-Is-Purelib: false\n"
                                f"Tag: {tag}\n".encode())]
    record = "\n".join(record_line(n, d) for n, d in files) + f"\n{dist}/RECORD,,\n"
    path = os.path.join(out_dir, f"rotblend-{version}-{tag}.whl")
    os.makedirs(out_dir, exist_ok=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files + [(f"{dist}/RECORD", record.encode())]:
            info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))  # the same bytes from the same build
            info.external_attr = (0o755 if name.endswith(".so") else 0o644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, data)
    return path


if __name__ == "__main__":
    if len(sys.argv) < 5:
        raise SystemExit(__doc__)
    print(pack(sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]))
