"""Blender's own start-up noise, told apart from what the tests look for. Used by tests/cli and, as
a filter (stdin to stdout), by tests/gui/run.sh."""
import re
import sys


def without_blender_noise(text):
    """text without Blender's own start-up error where Debian's Blender 5.2 lacks a module it wants
    (bl_pkg's traceback ending in "No module named 'cattrs'"): it says nothing about rotblend, and must
    neither fail a test nor pad a one-line refusal. Any other traceback stays."""
    text = re.sub(r"Exception in module register\(\): \S*/bl_pkg/__init__\.py\n", "", text)
    return re.sub(r"Traceback \(most recent call last\):\n(?:[ \t].*\n)*?.*/bl_pkg/(?:[ \t].*\n|.*\n)*?"
                  r"ModuleNotFoundError: No module named 'cattrs'\n", "", text)


if __name__ == "__main__":
    sys.stdout.write(without_blender_noise(sys.stdin.read()))
