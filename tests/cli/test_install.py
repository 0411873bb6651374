"""The zips install as a user installs them, into a fresh Blender (the add-on installer on 3.x,
`blender -c extension install-file` on 4.2+, which installs the extension's wheel for its Python),
and say clearly what is wrong when the native module is
missing or built for another Python. scripts/matrix.sh passes the one release zip it built on the
host (ROTBLEND_RELEASE_ZIP, with its modules for several Pythons) to every Blender of the matrix."""
import ast
import glob
import io
import json
import os
import re
import subprocess
import sys
import tomllib
import zipfile

import pytest
from conftest import ADDON_DIR, ENV, ROOT, run_blender

HERE = os.path.dirname(os.path.abspath(__file__))
RELEASE = os.environ.get("ROTBLEND_RELEASE_ZIP")  # the matrix's one extension zip, else this build's
RUNNING = f"{sys.version_info.major}{sys.version_info.minor}"  # Debian's Blender runs the system's Python


def blender_version():
    out = subprocess.run(["blender", "--version"], env=ENV, capture_output=True, text=True).stdout
    return tuple(int(x) for x in re.search(r"Blender (\d+)\.(\d+)", out).groups())


def extension_zip():
    if RELEASE:
        return RELEASE
    (z,) = glob.glob(os.path.join(ADDON_DIR, "rotblend-*-extension.zip"))
    return z


def legacy_zip():
    """The legacy zip (Blender 3.x): the release's, beside its extension zip, where it is given."""
    if RELEASE:
        beside = glob.glob(os.path.join(os.path.dirname(RELEASE), "rotblend-*-legacy.zip"))
        if beside:
            return beside[0]
    (z,) = glob.glob(os.path.join(ADDON_DIR, "rotblend-*-legacy.zip"))
    return z


def fresh(tmp_path):
    return {"BLENDER_USER_SCRIPTS": str(tmp_path / "scripts"), "BLENDER_USER_CONFIG": str(tmp_path / "config")}


def test_legacy_zip_installs_enables_and_bakes(tmp_path):
    r = run_blender("install_and_bake.py", legacy_zip(), env=fresh(tmp_path))
    assert r["enabled"], r.get("enable_error")
    assert r["installed_in"][0].startswith(str(tmp_path / "scripts"))
    assert r["bake"] == ["FINISHED"] and r["action"] == "obAction.rotblend" and r["keys"] == 21


def repacked(tmp_path, rename):
    """The legacy zip with its native modules left out, or (rename) one of them under that name."""
    out = tmp_path / "broken.zip"
    with zipfile.ZipFile(legacy_zip()) as src, zipfile.ZipFile(out, "w") as dst:
        modules = [i for i in src.infolist() if os.path.basename(i.filename).startswith("_core.")
                   and i.filename.endswith(".so")]
        for item in src.infolist():
            if item not in modules:
                dst.writestr(item.filename, src.read(item))
        if rename is not None:
            dst.writestr(os.path.join(os.path.dirname(modules[0].filename), rename), src.read(modules[0]))
    return str(out)


def test_missing_native_module_is_explained(tmp_path):
    r = run_blender("install_and_bake.py", repacked(tmp_path, None), env=fresh(tmp_path))
    assert not r["enabled"]
    assert "no native module in" in r["enable_error"]
    assert f"This Blender runs Python {sys.version_info.major}.{sys.version_info.minor}" in r["enable_error"]


def test_module_for_another_python_is_explained(tmp_path):
    r = run_blender("install_and_bake.py", repacked(tmp_path, "_core.cpython-310-x86_64-linux-gnu.so"),
                    env=fresh(tmp_path))
    assert not r["enabled"]
    assert "was built for Python 3.10" in r["enable_error"]
    assert f"This Blender runs Python {sys.version_info.major}.{sys.version_info.minor}" in r["enable_error"]
    assert f"needs _core.cpython-{RUNNING}" in r["enable_error"]


def wheels_of(extension):
    """{wheel file name: the names inside it} of an extension zip's wheels/."""
    out = {}
    with zipfile.ZipFile(extension) as f:
        for n in f.namelist():
            if n.startswith("wheels/") and n.endswith(".whl"):
                with zipfile.ZipFile(io.BytesIO(f.read(n))) as w:
                    out[os.path.basename(n)] = w.namelist()
    return out


def test_extension_zip_has_its_manifest_at_the_root():
    (z,) = glob.glob(os.path.join(ADDON_DIR, "rotblend-*-extension.zip"))
    with zipfile.ZipFile(z) as f:
        names = f.namelist()
        manifest = tomllib.loads(f.read("blender_manifest.toml").decode())
        init = f.read("__init__.py").decode()
    assert "__init__.py" in names and not any(n.endswith(".so") for n in names)  # native code comes as wheels
    # the wheels the manifest lists are those in the zip, each the package with one Python's module
    wheels = wheels_of(z)
    assert sorted(manifest["wheels"]) == sorted("./wheels/" + w for w in wheels) and wheels
    for w, inside in wheels.items():
        py = re.search(r"-cp3(\d+)-cp3\1-linux_x86_64\.whl$", w)[1]
        module = f"rotblend/_core.cpython-3{py}-x86_64-linux-gnu.so"
        assert {"rotblend/__init__.py", "rotblend/py.typed", module} <= set(inside)
        assert any(n.endswith(".dist-info/RECORD") for n in inside)
    assert manifest["schema_version"] == "1.0.0" and manifest["id"] == "rotblend" and manifest["type"] == "add-on"
    assert manifest["platforms"] and manifest["blender_version_min"] >= "4.2.0"
    for field in ("version", "name", "tagline", "maintainer", "license"):
        assert manifest[field]
    # one version, the project's (CMakeLists.txt), which names the zip: the build writes it into bl_info
    # (Blender 3.x) and the manifest (4.2+)
    bl_info = next(ast.literal_eval(n.value) for n in ast.parse(init).body
                   if isinstance(n, ast.Assign) and n.targets[0].id == "bl_info")
    project = re.search(r"project\(rotblend VERSION ([0-9.]+)", open(os.path.join(ROOT, "CMakeLists.txt")).read())[1]
    assert ".".join(map(str, bl_info["version"])) == manifest["version"] == project
    assert os.path.basename(z) == f"rotblend-{project}-extension.zip"


def test_the_zips_carry_a_module_for_this_blenders_python():
    with zipfile.ZipFile(legacy_zip()) as f:
        assert f"rotblend_addon/rotblend/_core.cpython-{RUNNING}-x86_64-linux-gnu.so" in f.namelist()
    wheels = wheels_of(extension_zip())
    running = next(w for w in wheels if f"-cp{RUNNING}-" in w)
    assert f"rotblend/_core.cpython-{RUNNING}-x86_64-linux-gnu.so" in wheels[running]


@pytest.mark.skipif(not RELEASE, reason="no release zip given (scripts/matrix.sh builds one on the host)")
def test_the_release_zip_serves_the_pythons_of_official_builds():
    # official Blender 4.2 to 5.0 bundle CPython 3.11, 5.1 and later 3.13
    wheels = wheels_of(RELEASE)
    for py in ("311", "313"):
        assert any(w.endswith(f"-cp{py}-cp{py}-linux_x86_64.whl") for w in wheels), wheels
    with zipfile.ZipFile(legacy_zip()) as f:
        for py in ("311", "313"):
            assert f"rotblend_addon/rotblend/_core.cpython-{py}-x86_64-linux-gnu.so" in f.namelist()


@pytest.mark.skipif(blender_version() < (4, 2), reason="Blender 4.2 brought the extension platform; 3.x installs "
                                                       "the legacy zip (the test above)")
def test_extension_zip_installs_with_blenders_own_command_and_bakes(tmp_path):
    env = dict(ENV, BLENDER_USER_RESOURCES=str(tmp_path / "user"))
    p = subprocess.run(["blender", "-b", "-c", "extension", "install-file", "-r", "user_default", "-e",
                        extension_zip()], env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    installed = glob.glob(str(tmp_path / "user" / "**" / "blender_manifest.toml"), recursive=True)
    assert installed and "rotblend" in open(installed[0]).read()
    # a fresh Blender with those preferences: the extension enabled, the operator baking
    script = os.path.join(HERE, "bake_with_operator.py")
    p = subprocess.run(["blender", "-b", "--python-exit-code", "1", "--python", script], env=env,
                       capture_output=True, text=True, timeout=300)
    lines = [line for line in p.stdout.splitlines() if line.startswith("RESULT ")]
    assert p.returncode == 0 and lines, p.stdout[-3000:] + p.stderr[-3000:]
    r = json.loads(lines[-1][len("RESULT "):])
    # the package came from the extension's wheel for this Python, which Blender installed
    assert r["module"] == "rotblend" and r["module_file"].startswith(str(tmp_path / "user")), r
    assert r["module_file"].endswith(f"site-packages/rotblend/_core.cpython-{RUNNING}-x86_64-linux-gnu.so"), r
    assert r["bake"] == ["FINISHED"] and r["action"] == "obAction.rotblend" and r["keys"] == 21


@pytest.mark.skipif(blender_version() < (4, 2), reason="Blender 4.2 brought `extension validate`")
def test_blender_validates_the_extension_zip():
    p = subprocess.run(["blender", "-b", "-c", "extension", "validate", extension_zip()], env=ENV,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and "Success" in p.stdout + p.stderr, p.stdout + p.stderr
