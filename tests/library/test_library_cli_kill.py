"""`skilltransfer library add` itself killed with SIGKILL mid-run: the library stays consistent (slow: an
interpreter start per kill; the fork-server test in test_library_kill.py kills Library.add a hundred times)."""

import os
import random
import signal
import subprocess
import sys
import time

import pytest
from library_skills import make_skill

from skilltransfer.library import Library
from skilltransfer.skills import save_skill

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL")]


def test_killing_the_add_command_leaves_every_listed_skill_loadable(tmp_path):
    files = [save_skill(make_skill(name=f"skill-{i}", fit_rmse=0.01 * i, seed=i), tmp_path / f"s{i}.npz") for i in range(30)]
    root = tmp_path / "lib"
    rng = random.Random(0)
    command = [sys.executable, "-m", "skilltransfer", "library", "add", *map(str, files), "-L", str(root)]
    for _ in range(20):
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                   env={**os.environ, "PYTHONUNBUFFERED": "1"})
        time.sleep(rng.uniform(1.0, 4.0))  # the interpreter's start-up, then somewhere inside the 30 adds
        process.send_signal(signal.SIGKILL)
        process.wait()
        report = Library(root).check(load=True)
        assert report.problems == ()
    stored = Library(root).list()
    assert stored and all(Library(root).get(r.name, r.version) is not None for r in stored)
