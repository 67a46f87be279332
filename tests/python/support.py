"""Paths and helpers shared by the Python tool tests (run with Debian's /usr/bin/python3)."""

import os
import subprocess
import sys
import tempfile
import unittest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TOOLS = os.path.join(REPO, "tools")
EXAMPLES = os.path.join(REPO, "examples", "finite-mdp")
for folder in (TOOLS, EXAMPLES):
    if folder not in sys.path:
        sys.path.insert(0, folder)


def run_tool(script, *args, cwd=None, pythonpath=None):
    """Runs tools/<script> with this interpreter; the result has returncode, stdout, stderr."""
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    env.pop("PYTHONPATH", None)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    return subprocess.run([sys.executable, "-B", os.path.join(TOOLS, script), *map(str, args)],
                          cwd=cwd, env=env, capture_output=True, text=True, timeout=120)


def assert_refused(test, result, prefix, folder, files_before):
    """Exit status 2, nothing on stdout, one line on stderr starting with `prefix`, and the
    folder holds exactly the files it held before (no output, no temporary file)."""
    test.assertEqual(result.returncode, 2, result.stderr + result.stdout)
    test.assertEqual(result.stdout, "")
    lines = result.stderr.splitlines()
    test.assertEqual(len(lines), 1, result.stderr)
    test.assertTrue(lines[0].startswith(prefix), f"{lines[0]!r} does not start with {prefix!r}")
    test.assertEqual(sorted(os.listdir(folder)), sorted(files_before))


class FolderTestCase(unittest.TestCase):
    """A test with its own temporary folder, self.dir, removed afterwards."""

    def setUp(self):
        self._dir = tempfile.TemporaryDirectory()
        self.dir = self._dir.name

    def tearDown(self):
        self._dir.cleanup()
