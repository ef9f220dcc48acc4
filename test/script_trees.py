"""For the tests of the tree checkers (scripts/layers, scripts/rooms): a package tree of given files in a temporary
directory, and a checker run on it."""
import os
import subprocess
import sys
import tempfile

SCRIPTS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts")


def tree(files):
    """A temporary directory holding `files` (relative path -> text)."""
    root = tempfile.mkdtemp()
    for path, text in files.items():
        full = os.path.join(root, path)
        os.makedirs(os.path.dirname(full), exist_ok=True)
        with open(full, "w") as f:
            f.write(text)
    return root


def run(script, root):
    """scripts/<script> on the tree at root: its exit code and output."""
    return subprocess.run([sys.executable, os.path.join(SCRIPTS, script), root], capture_output=True, text=True)
