"""robomimic-style HDF5 files: a file laid out by robomimic's conventions (raw h5py) reads with the right
shapes and time stamps; DemoSets round-trip; the writer follows the same conventions."""

import json
import warnings
from dataclasses import replace

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import skilltransfer as st
from skilltransfer import Demonstration, DemoSet, FileFormatError, Signal
from skilltransfer.cli import app
from skilltransfer.io import detect_format, robomimic

LENGTHS = {"demo_0": 40, "demo_1": 55, "demo_2": 47, "demo_10": 31}  # demo_10 sorts after demo_2
ENV_ARGS = {"env_name": "Lift", "type": 1,
            "env_kwargs": {"control_freq": 20, "robots": ["Panda"], "controller_configs": {"type": "OSC_POSE"}}}


def _obs(n, seed):
    """The low-dimensional and image observations robosuite records, with recognisable values."""
    rng = np.random.default_rng(seed)
    angle = np.linspace(0.0, 1.0, n)
    quat = np.column_stack([np.zeros(n), np.zeros(n), np.sin(angle / 2), np.cos(angle / 2)])  # x y z w
    return {
        "robot0_joint_pos": rng.normal(size=(n, 7)),
        "robot0_joint_vel": rng.normal(size=(n, 7)),
        "robot0_eef_pos": rng.normal(size=(n, 3)),
        "robot0_eef_quat": quat,
        "robot0_gripper_qpos": rng.normal(size=(n, 2)),
        "object": rng.normal(size=(n, 10)),
        "agentview_image": rng.integers(0, 255, size=(n, 8, 8, 3), dtype=np.uint8),
    }


def write_robomimic_file(path, *, env_args=ENV_ARGS, lengths=LENGTHS):
    """A file as robomimic's dataset scripts write it (never through skilltransfer's writer)."""
    observations = {}
    with h5py.File(path, "w") as f:
        data = f.create_group("data")
        for seed, (name, n) in enumerate(lengths.items()):
            group = data.create_group(name)
            group.attrs["num_samples"] = n
            group.attrs["model_file"] = "<mujoco model='lift'/>"
            obs = _obs(n, seed)
            observations[name] = obs
            for key, values in obs.items():
                group.create_dataset(f"obs/{key}", data=values)
                group.create_dataset(f"next_obs/{key}", data=np.concatenate([values[1:], values[-1:]]))
            group.create_dataset("actions", data=np.clip(np.random.default_rng(seed).normal(size=(n, 7)), -1, 1))
            group.create_dataset("rewards", data=np.r_[np.zeros(n - 1), 1.0])
            group.create_dataset("dones", data=np.r_[np.zeros(n - 1, dtype=np.int64), 1])
            group.create_dataset("states", data=np.zeros((n, 32)))
        data.attrs["total"] = sum(lengths.values())
        if env_args is not None:
            data.attrs["env_args"] = json.dumps(env_args)
        mask = f.create_group("mask")
        mask.create_dataset("train", data=np.array([b"demo_0", b"demo_2", b"demo_10"]))
        mask.create_dataset("valid", data=np.array([b"demo_1"]))
    return observations


def _load_quiet(path, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return st.load(path, **options)


def test_a_robomimic_file_loads_with_the_right_shapes_and_time_stamps(tmp_path):
    path = tmp_path / "lift.hdf5"
    observations = write_robomimic_file(path)
    assert detect_format(path) == "robomimic"
    with pytest.warns(UserWarning, match="not read into the DemoSet") as caught:
        demos = st.load(path)
    assert isinstance(demos, DemoSet)
    assert demos.names == ("demo_0", "demo_1", "demo_2", "demo_10")
    assert demos.fields == ("q", "qd", "x")
    for demo in demos:
        n, obs = LENGTHS[demo.name], observations[demo.name]
        assert demo.q.shape == (n, 7) and demo.qd.shape == (n, 7) and demo.x.shape == (n, 3)
        np.testing.assert_array_equal(demo.t, np.arange(n) / 20.0)  # 20 Hz control_freq
        assert demo.t[1] - demo.t[0] == pytest.approx(0.05) and demo.duration_s == pytest.approx((n - 1) / 20)
        np.testing.assert_array_equal(demo.q, obs["robot0_joint_pos"])
        np.testing.assert_array_equal(demo.qd, obs["robot0_joint_vel"])
        np.testing.assert_array_equal(demo.x, obs["robot0_eef_pos"])
        assert demo.columns["x"] == ("x", "y", "z")
    assert demos.meta["task"] == "Lift" and demos.meta["robomimic"]["env_args"] == ENV_ARGS
    unread = demos.meta["robomimic"]["unread"]
    for key in ("actions", "rewards", "dones", "states", "obs/object", "obs/agentview_image", "next_obs/object"):
        assert key in unread
    assert "obs/robot0_joint_pos" not in unread
    assert "obs/agentview_image" in str(caught[0].message)


def test_pose_reads_position_and_quaternion(tmp_path):
    path = tmp_path / "lift.hdf5"
    observations = write_robomimic_file(path)
    demos = _load_quiet(path, pose=True)
    demo = demos["demo_2"]
    assert demo.x.shape == (47, 7) and demo.columns["x"] == ("x", "y", "z", "qx", "qy", "qz", "qw")
    np.testing.assert_array_equal(demo.x[:, :3], observations["demo_2"]["robot0_eef_pos"])
    np.testing.assert_array_equal(demo.x[:, 3:], observations["demo_2"]["robot0_eef_quat"])
    assert np.allclose(np.linalg.norm(demo.x[:, 3:], axis=1), 1.0)


def test_filter_key_reads_a_split(tmp_path):
    path = tmp_path / "lift.hdf5"
    write_robomimic_file(path)
    assert _load_quiet(path, filter_key="train").names == ("demo_0", "demo_2", "demo_10")
    assert _load_quiet(path, filter_key="valid").names == ("demo_1",)
    with pytest.raises(FileFormatError, match=r"no '/mask/test'.*\['train', 'valid'\]"):
        _load_quiet(path, filter_key="test")


def test_the_key_mapping_is_overridable(tmp_path):
    path = tmp_path / "lift.hdf5"
    observations = write_robomimic_file(path)
    demos = _load_quiet(path, keys={"q": ["obs/robot0_joint_pos", "obs/robot0_gripper_qpos"], "qd": None,
                                    "x": "obs/object", "force": "actions"})
    demo = demos["demo_1"]
    assert demos.fields == ("q", "x", "force")
    assert demo.q.shape == (55, 9) and demo.x.shape == (55, 10) and demo.force.shape == (55, 7)
    np.testing.assert_array_equal(demo.q[:, 7:], observations["demo_1"]["robot0_gripper_qpos"])
    assert "actions" not in demos.meta["robomimic"]["unread"]


def test_a_key_you_name_must_be_there_and_hold_numbers_per_step(tmp_path):
    path = tmp_path / "lift.hdf5"
    write_robomimic_file(path)
    with pytest.raises(FileFormatError, match=r"lift\.hdf5: data/demo_0/obs/robot0_eef_vel is missing \(mapped to 'xd'\)"):
        _load_quiet(path, keys={"xd": "obs/robot0_eef_vel"})
    with pytest.raises(FileFormatError, match=r"data/demo_0/obs/agentview_image: has shape \(40, 8, 8, 3\)"):
        _load_quiet(path, keys={"x": "obs/agentview_image"})
    with pytest.raises(ValueError, match="keys: unknown field 'pos'"):
        st.load(path, keys={"pos": "obs/robot0_eef_pos"})


def test_the_rate_comes_from_env_args_or_rate_hz_and_never_silently(tmp_path):
    path = tmp_path / "nofreq.hdf5"
    write_robomimic_file(path, env_args={"env_name": "Hopper", "type": 2, "env_kwargs": {}})
    with pytest.raises(ValueError, match=r"nofreq\.hdf5: no control rate.*env_kwargs\.control_freq.*rate_hz="):
        _load_quiet(path)
    demos = _load_quiet(path, rate_hz=10)
    np.testing.assert_array_equal(demos["demo_1"].t, np.arange(55) / 10.0)
    bare = tmp_path / "noargs.hdf5"
    write_robomimic_file(bare, env_args=None)
    with pytest.raises(ValueError, match="env_args.*rate_hz="):
        _load_quiet(bare)
    assert _load_quiet(bare, rate_hz=15)[0].t[1] == pytest.approx(1 / 15)
    write_robomimic_file(tmp_path / "lift.hdf5")
    with pytest.raises(ValueError, match=r"rate_hz=10 contradicts the file's control frequency 20 Hz"):
        _load_quiet(tmp_path / "lift.hdf5", rate_hz=10)
    assert _load_quiet(tmp_path / "lift.hdf5", rate_hz=20.0)[0].t[1] == 0.05


def test_inconsistent_lengths_are_errors_that_name_the_demonstration(tmp_path):
    path = tmp_path / "lift.hdf5"
    write_robomimic_file(path)
    with h5py.File(path, "a") as f:
        f["data/demo_2"].attrs["num_samples"] = 50
    with pytest.raises(FileFormatError, match=r"data/demo_2: attrs num_samples=50 but the mapped datasets have 47 rows"):
        _load_quiet(path)
    with h5py.File(path, "a") as f:
        f["data/demo_2"].attrs["num_samples"] = 47
        del f["data/demo_1/obs/robot0_joint_vel"]
        f["data/demo_1/obs/robot0_joint_vel"] = np.zeros((54, 7))
    with pytest.raises(FileFormatError, match=r"data/demo_1: the fields have different lengths .*'qd': 54"):
        _load_quiet(path)


def _demoset(rate=100.0, t0=0.25):
    rng = np.random.default_rng(3)
    demos = []
    for i, n in enumerate((30, 44)):
        t = t0 + np.arange(n) / rate
        angle = np.linspace(0, 2, n)
        x = np.column_stack([rng.normal(size=(n, 3)), np.zeros((n, 2)), np.sin(angle / 2), np.cos(angle / 2)])
        demos.append(Demonstration(t=t, q=rng.normal(size=(n, 3)), qd=rng.normal(size=(n, 3)), x=x,
                                   stiffness=rng.uniform(0.1, 1.0, size=(n, 1)), force=rng.normal(size=(n, 6)),
                                   score=3.0 + i, name=f"wipe_{i}", meta={"subject": "s1", "trial": i},
                                   columns={"q": ["s0", "s1", "e0"]}))
    return DemoSet(demos, meta={"task": "wiping", "robot": "baxter"})


def test_round_trip_is_exact_and_follows_robomimic_conventions(tmp_path):
    demos = _demoset()
    path = tmp_path / "wipe.hdf5"
    st.save(demos, path, format="robomimic")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing unread in a file this library wrote
        back = st.load(path)
    assert back.meta == demos.meta and back.names == demos.names
    for a, b in zip(demos, back):
        np.testing.assert_allclose(b.t, a.t, rtol=0, atol=1e-12)
        assert replace(a, t=b.t).equals(b)
    with h5py.File(path, "r") as f:  # what robomimic itself reads
        data = f["data"]
        assert sorted(data) == ["demo_0", "demo_1"] and int(data.attrs["total"]) == 74
        env_args = json.loads(data.attrs["env_args"])
        assert env_args["env_name"] == "wiping" and env_args["env_kwargs"]["control_freq"] == 100
        demo = data["demo_1"]
        assert int(demo.attrs["num_samples"]) == 44
        assert demo["obs/robot0_joint_pos"].shape == (44, 3) and demo["obs/robot0_joint_vel"].shape == (44, 3)
        assert demo["obs/robot0_eef_pos"].shape == (44, 3) and demo["obs/robot0_eef_quat"].shape == (44, 4)
        assert demo["obs/force"].shape == (44, 6) and demo["obs/stiffness"].shape == (44, 1)
        np.testing.assert_array_equal(demo["actions"][()], demos[1].q)
        assert demo["rewards"].shape == (44,) and demo["dones"][-1] == 1 and demo["dones"][()].sum() == 1


def test_a_read_file_writes_back_with_its_env_args(tmp_path):
    src = tmp_path / "lift.hdf5"
    write_robomimic_file(src)
    demos = _load_quiet(src, pose=True)
    st.save(demos, tmp_path / "copy.hdf5", format="robomimic", actions="x")
    with h5py.File(tmp_path / "copy.hdf5", "r") as f:
        assert json.loads(f["data"].attrs["env_args"]) == ENV_ARGS
        np.testing.assert_array_equal(f["data/demo_3/actions"][()], demos["demo_10"].x)
    again = st.load(tmp_path / "copy.hdf5")
    assert again.equals(demos)


def test_the_writer_refuses_what_robomimic_cannot_hold(tmp_path):
    demos = _demoset()
    jitter = replace(demos[0], t=demos[0].t + np.r_[0.0, 1e-4, np.zeros(28)])
    with pytest.raises(ValueError, match=r"t: robomimic needs samples at one uniform rate; demonstration 'wipe_0' \(mean rate 100 Hz\) has t\[1\]=0.2601 s"):
        robomimic.write(jitter, tmp_path / "a.hdf5")
    slower = replace(demos[1], t=np.arange(44) / 50.0)
    with pytest.raises(ValueError, match=r"'wipe_1' \(mean rate 50 Hz\) has t\[43\]=0.86 s, 0.43 s off the uniform grid of 100 Hz \(the rate of 'wipe_0'\)"):
        robomimic.write(DemoSet([demos[0], slower]), tmp_path / "a.hdf5")
    with_emg = replace(demos[0], emg=Signal(np.zeros((300, 8)), 1000.0))
    with pytest.raises(ValueError, match="emg: robomimic files hold one sample per control step"):
        robomimic.write(with_emg, tmp_path / "a.hdf5")
    with pytest.raises(ValueError, match="actions: expected 'auto', None or one of"):
        robomimic.write(demos, tmp_path / "a.hdf5", actions="xd")
    with pytest.raises(ValueError, match="control_freq=20 Hz contradicts the demonstrations' rate 100 Hz"):
        robomimic.write(demos, tmp_path / "a.hdf5", env_args={"env_name": "Lift", "env_kwargs": {"control_freq": 20}})
    assert not (tmp_path / "a.hdf5").exists()


def test_a_users_robomimic_file_is_never_overwritten(tmp_path):
    path = tmp_path / "lift.hdf5"
    write_robomimic_file(path)
    with pytest.raises(FileExistsError):
        st.save(_demoset(), path, format="robomimic")
    assert detect_format(path, for_writing=True) == "hdf5"
    ours = tmp_path / "ours.hdf5"
    st.save(_demoset(), ours, format="robomimic")
    assert detect_format(ours, for_writing=True) == "robomimic"
    st.save(_demoset()[:1], ours)  # an output of the same format is replaced
    assert len(st.load(ours)) == 1


def test_skilltransfer_import_converts_a_robomimic_file(tmp_path):
    write_robomimic_file(tmp_path / "lift.hdf5")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = CliRunner().invoke(app, ["import", str(tmp_path / "lift.hdf5"), "-o", str(tmp_path / "lift.h5")])
    assert result.exit_code == 0, result.output
    assert "4 demonstrations" in result.output.splitlines()[-1]
    assert _load_quiet(tmp_path / "lift.h5").equals(_load_quiet(tmp_path / "lift.hdf5"))


def test_a_float32_clock_is_written_only_when_its_offset_is_allowed(tmp_path):
    t32 = (np.arange(400) / 100.0).astype(np.float32).astype(np.float64)  # as LeRobot stores time stamps
    demo = Demonstration(t=t32, q=np.zeros((400, 2)), name="ep0")
    with pytest.raises(ValueError, match=r"t\[\d+\]=.* off the uniform grid.*or allow the offset with tolerance_s="):
        robomimic.write(demo, tmp_path / "a.hdf5")
    robomimic.write(demo, tmp_path / "a.hdf5", tolerance_s=1e-6)
    with h5py.File(tmp_path / "a.hdf5", "r") as f:
        assert json.loads(f["data"].attrs["env_args"])["env_kwargs"]["control_freq"] == 100
    back = st.load(tmp_path / "a.hdf5")[0]
    np.testing.assert_array_equal(back.t, np.arange(400) / 100.0)
    assert np.abs(back.t - t32).max() < 1e-6
