"""The pipeline end to end (quick setting), its stages' saved results, resuming, and the demo command."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from skilltransfer.cli import app
from skilltransfer.data import Demonstration
from skilltransfer.pipeline import STAGES, Pipeline, PipelineConfig
from skilltransfer.pipeline.segments import segment_carry
from skilltransfer.report import check_report


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("pipeline") / "run"
    pipeline = Pipeline(PipelineConfig.quick(seed=0), out)
    return pipeline, pipeline.run()


def test_the_semg_stiffness_follows_the_ground_truth(run):
    _, results = run
    ev = results["evaluation"]
    # Measured 0.971-0.978 per axis and demonstration (quick, seed 0); the issue asks > 0.9.
    assert ev["stiffness_r_min"] > 0.95
    assert min(ev["indicator_r"]) > 0.95 and ev["indicator_mean_abs_error"] < 0.05


def test_grasp_and_release_are_found_within_50_ms(run):
    _, results = run
    assert results["evaluation"]["grasp_error_max_s"] < 0.05
    assert results["evaluation"]["release_error_max_s"] < 0.05


def test_the_book_outcome_heavier_object_needs_the_generalised_stiffness(run):
    _, results = run
    m = results["reproduction"]
    assert m["demonstrated_light"]["success"] and m["generalised"]["success"]
    assert not m["demonstrated"]["success"] and m["demonstrated"]["obstacle_contacts"] > 0
    assert not m["soft"]["success"] and m["rigid"]["success"]
    # the generalised goal is the demonstrated one × 1.40 kg / the mass the load shows
    gen = results["generalisation"]
    assert gen["demonstrated_mass_kg"] == pytest.approx(0.83, abs=0.02)
    assert gen["generalised_stiffness_goal"] == pytest.approx(
        min(1.0, gen["demonstrated_stiffness_goal"] * 1.40 / gen["demonstrated_mass_kg"]))
    assert m["generalised"]["obstacle_clearance_m"] > m["demonstrated"]["obstacle_clearance_m"] + 0.002
    assert results["evaluation"]["agrees"]


def test_every_stage_saved_its_result_and_the_run_resumes_identically(run, tmp_path):
    pipeline, results = run
    for name in ("demos.h5", "calibration.npz", "truth.npz", "stiffness.npz", "segments.json", "skill_carry.npz",
                 "aligned_reach.h5", "motions.npz", "generalisation.json", "reproduction.json", "traces.npz",
                 "evaluation.json", "config.toml"):
        assert (pipeline.out / name).is_file(), name
    again = Pipeline(pipeline.config, pipeline.out).run(start="generalise")
    assert again["reproduction"] == results["reproduction"]
    assert set(again["timings_s"]) == set(STAGES[STAGES.index("generalise"):])
    assert json.loads((pipeline.out / "reproduction.json").read_text())["generalised"]["success"] is True


def test_starting_late_without_an_earlier_run_is_refused(tmp_path):
    with pytest.raises(FileNotFoundError, match="no config.toml of an earlier run"):
        Pipeline(PipelineConfig.quick(), tmp_path / "empty").run(start="learn")


def test_kept_stages_must_have_been_made_with_the_same_settings(run):
    pipeline, _ = run
    before = (pipeline.out / "config.toml").read_text()
    with pytest.raises(ValueError, match="kept stage 'demonstrate' was made with other settings \\(seed 0 -> 7\\)"):
        Pipeline(pipeline.config.replace(seed=7), pipeline.out).run(start="evaluate")
    with pytest.raises(ValueError, match="kept stage 'learn'.*n_basis_motion 50 -> 20"):
        Pipeline(pipeline.config.replace(n_basis_motion=20), pipeline.out).run(start="reproduce")
    assert (pipeline.out / "config.toml").read_text() == before  # a refused run changes nothing


def test_a_changed_later_setting_redoes_those_stages_with_the_heavier_mass_simulated(run, tmp_path):
    import shutil

    pipeline, results = run
    copy = tmp_path / "copy"
    shutil.copytree(pipeline.out, copy)
    (copy / "evaluation.json").write_text("{}")  # a stale later output must not survive
    heavier = pipeline.config.replace(heavy_mass_kg=1.2, conditions=("generalised",))
    again = Pipeline(heavier, copy).run(start="generalise")
    m = again["reproduction"]["generalised"]
    assert m["mass_kg"] == pytest.approx(1.2)  # the scene carries the mass the generalisation was told
    assert again["generalisation"]["generalised_stiffness_goal"] == pytest.approx(
        min(1.0, results["generalisation"]["demonstrated_stiffness_goal"] * 1.2 / results["generalisation"]["demonstrated_mass_kg"]))
    assert json.loads((copy / "evaluation.json").read_text())["claims"] == {"heavy_object_generalised_stiffness_succeeds": True}
    assert not (copy / "report").exists()


def test_a_foreign_directory_is_not_used_as_a_run_directory(tmp_path):
    (tmp_path / "thesis.tex").write_text("mine")
    with pytest.raises(FileExistsError, match="not a pipeline run directory"):
        Pipeline(PipelineConfig.quick(), tmp_path)


def test_a_new_task_brings_its_own_defaults_and_the_bottle_bounds_its_mass():
    assert PipelineConfig().replace(task="water_lifting").clearance_m == 0.05
    assert PipelineConfig(clearance_m=0.03).replace(task="water_lifting").clearance_m == 0.03
    assert PipelineConfig(task="water_lifting").heavy_mass_kg == pytest.approx(0.55)
    with pytest.raises(ValueError, match="heavy_mass_kg: a water bottle"):
        PipelineConfig(task="water_lifting", heavy_mass_kg=1.4)


def test_config_round_trips_through_toml_and_refuses_bad_keys(tmp_path):
    config = PipelineConfig(seed=4, alignment="gtw", goal_offset_m=(0.05, 0.0, 0.0), conditions=("generalised",))
    path = config.write(tmp_path / "c.toml")
    assert PipelineConfig.from_toml(path) == config
    (tmp_path / "bad.toml").write_text("seeds = 3\n")
    with pytest.raises(ValueError, match="unknown keys \\['seeds'\\]"):
        PipelineConfig.from_toml(tmp_path / "bad.toml")
    (tmp_path / "typed.toml").write_text('n_demonstrations = "six"\n')
    with pytest.raises(ValueError, match="n_demonstrations: expected a int"):
        PipelineConfig.from_toml(tmp_path / "typed.toml")


@pytest.mark.parametrize("field, value, match", [
    ("alignment", "soft-dtw", "alignment"), ("goal_offset_m", (0.0, 0.0, 0.05), "goal_offset_m"),
    ("goal_offset_m", (float("nan"), 0.0, 0.0), "goal_offset_m"), ("goal_offset_m", (0.5, 0.0, 0.0), "at most 0.2 m"),
    ("goal_offset_m", ("a", 0, 0), "goal_offset_m"), ("conditions", ("soft", "soft"), "each condition once"),
    ("variability", 5.0, "variability"), ("conditions", ("lucky",), "conditions"),
    ("n_demonstrations", 1, "n_demonstrations"), ("seed", -1, "seed")])
def test_bad_settings_are_named(field, value, match):
    with pytest.raises(ValueError, match=match):
        PipelineConfig(**{field: value})


def test_segmentation_on_a_synthetic_carry():
    """A load that comes on at 2.0 s and goes off at 6.0 s, pauses 1.5-2.1 s and 6.0-6.6 s."""
    t = np.arange(0, 8, 0.01)
    load = np.interp(t, [0, 2.0, 2.2, 5.9, 6.0, 6.6, 6.61, 8], [0, 0, 9, 9, 4, 4, 0, 0])
    speed = np.where(((t > 1.5) & (t < 2.1)) | ((t > 6.0) & (t < 6.6)), 0.0, 0.2)
    x = np.column_stack([np.cumsum(speed) * 0.01, np.zeros_like(t), np.zeros_like(t)])
    demo = Demonstration(t=t, x=x, xd=np.column_stack([speed, 0 * t, 0 * t]), force=np.column_stack([0 * t, 0 * t, -load]),
                         name="synthetic")
    seg = segment_carry(demo, theta=2.0, still_speed=0.01)
    assert t[seg.lift] == pytest.approx(2.0, abs=0.011) and t[seg.set_down] == pytest.approx(6.0, abs=0.011)
    assert t[seg.grasp] == pytest.approx(1.75, abs=0.011)  # middle of the pause up to the lift-off (1.5-2.0 s)
    assert t[seg.release] == pytest.approx(6.59, abs=0.011)  # end of the pause after the set-down
    flat = Demonstration(t=t, x=x, force=np.zeros((t.size, 3)), name="nothing")
    with pytest.raises(ValueError, match="'nothing'.*never comes on"):
        segment_carry(flat)


def test_demo_command_writes_a_report_that_renders(tmp_path):
    out = tmp_path / "demo"
    result = CliRunner().invoke(app, ["demo", "--quick", "--seed", "0", "--out", str(out)], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    lines = result.output.strip().splitlines()
    assert lines[-2] == f"report: {out / 'report' / 'index.html'}" and lines[-1].startswith("results: ")
    assert "DISAGREES" not in result.output
    page = check_report(out / "report" / "index.html")
    assert set(page["figures"]) == {f"figures/{n}.png" for n in
                                    ("semg", "stiffness", "segments", "aligned", "generalised", "reproduction")}
    assert all(w > 400 and h > 200 for w, h in page["figures"].values())
    assert page["results"]["reproduction"]["generalised"]["success"] is True
    again = CliRunner().invoke(app, ["demo", "--out", str(out), "--from", "evaluate"], env={"COLUMNS": "200"})
    assert again.exit_code == 0, again.output


@pytest.mark.parametrize("args, message", [
    (["--from", "dance"], "start: expected one of"),
    (["--config", "missing.toml"], "missing.toml"),
])
def test_demo_command_names_bad_options(args, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, ["demo", "--quick", "--out", str(tmp_path / "run"), *args])
    assert result.exit_code == 2 and message in result.output


def test_demo_command_refuses_an_out_that_is_a_file(tmp_path):
    (tmp_path / "report.pdf").write_text("mine")
    result = CliRunner().invoke(app, ["demo", "--quick", "--out", str(tmp_path / "report.pdf")])
    assert result.exit_code == 2 and "not a pipeline run directory" in result.output
    assert (tmp_path / "report.pdf").read_text() == "mine"


def test_demo_command_refuses_a_foreign_out_directory(tmp_path):
    (tmp_path / "notes.txt").write_text("keep")
    result = CliRunner().invoke(app, ["demo", "--quick", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "not a pipeline run directory" in result.output
