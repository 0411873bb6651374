import bpy
import pytest

import rotblend_addon


@pytest.fixture(scope="session", autouse=True)
def addon():
    rotblend_addon.register()
    yield rotblend_addon
    rotblend_addon.unregister()


@pytest.fixture
def native():
    return rotblend_addon.native.load()


@pytest.fixture(autouse=True)
def empty_scene():
    bpy.ops.wm.read_homefile(use_empty=True)
    yield bpy.context.scene
