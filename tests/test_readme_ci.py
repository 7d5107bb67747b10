"""README's Quickstart is what CI runs: two commands, the first the main job, the second the tests."""

import importlib.util
import pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent


def _quickstart():
    spec = importlib.util.spec_from_file_location("quickstart", ROOT / ".ci" / "quickstart.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.commands((ROOT / "README.md").read_text(encoding="utf-8"))


def test_quickstart_has_exactly_the_two_commands():
    first, second = _quickstart()
    assert first.startswith("pip install ") and first.endswith("&& skilltransfer demo")
    assert second.startswith('pip install ".[test]"') and second.endswith("python -m pytest")


def test_ci_runs_the_readme_commands():
    script = (ROOT / ".ci" / "run").read_text()
    assert "set -euo pipefail" in script
    assert "python .ci/quickstart.py" in script and "python3 -m venv .ci-venv" in script
