"""docs/experiments.md: generated from the experiments' JSON, it covers every registered experiment."""

import importlib.util
import pathlib
import re

import pytest

from skilltransfer import experiments

ROOT = pathlib.Path(__file__).resolve().parent.parent


def _generator():
    spec = importlib.util.spec_from_file_location("experiments_page", ROOT / "docs" / "experiments_page.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_page_covers_every_registered_experiment_and_at_least_80_percent_agree():
    text = (ROOT / "docs" / "experiments.md").read_text(encoding="utf-8")
    listed = re.findall(r"^\| `(\w+)` \| \d \| (\d+)/(\d+) \|$", text, re.M)
    assert sorted(name for name, *_ in listed) == sorted(experiments.names())
    agree, total = sum(int(a) for _, a, _ in listed), sum(int(n) for *_, n in listed)
    assert agree / total >= 0.8
    assert f"**{agree} agree" in text


def test_a_disagreement_without_a_note_is_refused():
    result = {"name": "lifting", "book": {"claim": "x"}, "agrees": {"ok": True, "bad": False}, "notes": {}, "seed": 0,
              "quick": True}
    with pytest.raises(SystemExit, match="lifting: bad"):
        _generator().page([result], "skilltransfer experiments --quick --json")
    result["notes"] = {"bad": "explained"}
    assert "| bad | **no** | explained |" in _generator().page([result], "cmd")
