"""The zips install as a user installs them, into a fresh Blender, and say clearly what is wrong when
the native module is missing or built for another Python."""
import ast
import glob
import os
import sys
import tomllib
import zipfile

from conftest import ADDON_DIR, ROOT, run_blender


def legacy_zip():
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
    """The legacy zip with its native module renamed (to None: left out)."""
    out = tmp_path / "broken.zip"
    with zipfile.ZipFile(legacy_zip()) as src, zipfile.ZipFile(out, "w") as dst:
        for item in src.infolist():
            name = item.filename
            if os.path.basename(name).startswith("rotblend.") and name.endswith(".so"):
                if rename is None:
                    continue
                name = os.path.join(os.path.dirname(name), rename)
            dst.writestr(name, src.read(item))
    return str(out)


def test_missing_native_module_is_explained(tmp_path):
    r = run_blender("install_and_bake.py", repacked(tmp_path, None), env=fresh(tmp_path))
    assert not r["enabled"]
    assert "no native module in" in r["enable_error"]
    assert f"This Blender runs Python {sys.version_info.major}.{sys.version_info.minor}" in r["enable_error"]


def test_module_for_another_python_is_explained(tmp_path):
    r = run_blender("install_and_bake.py", repacked(tmp_path, "rotblend.cpython-310-x86_64-linux-gnu.so"),
                    env=fresh(tmp_path))
    assert not r["enabled"]
    assert "was built for Python 3.10" in r["enable_error"]
    assert f"This Blender runs Python {sys.version_info.major}.{sys.version_info.minor}" in r["enable_error"]
    assert "needs rotblend.cpython-311" in r["enable_error"]


def test_extension_zip_has_its_manifest_at_the_root():
    (z,) = glob.glob(os.path.join(ADDON_DIR, "rotblend-*-extension.zip"))
    with zipfile.ZipFile(z) as f:
        names = f.namelist()
        manifest = tomllib.loads(f.read("blender_manifest.toml").decode())
    assert "__init__.py" in names and any(n.startswith("rotblend.") and n.endswith(".so") for n in names)
    assert manifest["schema_version"] == "1.0.0" and manifest["id"] == "rotblend" and manifest["type"] == "add-on"
    assert manifest["platforms"] and manifest["blender_version_min"] >= "4.2.0"
    for field in ("version", "name", "tagline", "maintainer", "license"):
        assert manifest[field]
    # one version: bl_info's (Blender 3.x) is the manifest's (4.2+)
    tree = ast.parse(open(os.path.join(ROOT, "addon", "__init__.py")).read())
    bl_info = next(ast.literal_eval(n.value) for n in tree.body
                   if isinstance(n, ast.Assign) and n.targets[0].id == "bl_info")
    assert ".".join(map(str, bl_info["version"])) == manifest["version"]
