"""The Python examples in README.md and docs/ run as written."""

import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
PAGES = ["README.md", "docs/primitives.md", "docs/emg.md", "docs/data.md", "docs/robots.md", "docs/sim.md",
         "docs/control.md", "docs/segmentation.md",
         "docs/hsmm.md", "docs/teleoperation.md", "docs/skills.md", "docs/pipeline.md", "docs/scale.md",
         "docs/streaming.md", "docs/library.md"]


def _blocks():
    for page in PAGES:
        for i, code in enumerate(re.findall(r"```python\n(.*?)```", (ROOT / page).read_text(encoding="utf-8"), re.S)):
            yield pytest.param(code, id=f"{page}#{i}")


@pytest.mark.parametrize("code", list(_blocks()))
def test_example_runs(code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "<docs example>", "exec"), {})
