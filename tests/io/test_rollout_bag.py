"""A reproduction rollout exported as a Demonstration and as a ROS 2 bag, read back by skilltransfer and by
rosbags itself (the messages a ROS tool would see)."""

import numpy as np
import pytest

import skilltransfer as st
from skilltransfer import robots, sim
from skilltransfer.control import JointImpedance
from skilltransfer.control.protocol import Reference
from skilltransfer.io.rollout_export import rollout_to_demonstration, write_rollout_bag

AnyReader = pytest.importorskip("rosbags.highlevel").AnyReader
T = 300


def _rollout():
    """A 1 kHz run whose tool turns 5 rad about z (through qw < 0) while pushing with a known wrench."""
    t = np.cumsum(np.full(T, 0.001)) - 0.001  # summed like a simulator's clock: float noise below 1 ns
    angle = np.linspace(0.0, 5.0, T)
    pose = np.tile(np.eye(4), (T, 1, 1))
    pose[:, 0, 0], pose[:, 0, 1] = np.cos(angle), -np.sin(angle)
    pose[:, 1, 0], pose[:, 1, 1] = np.sin(angle), np.cos(angle)
    pose[:, :3, 3] = np.column_stack([0.5 + 0.1 * t, 0.2 * np.ones(T), 0.3 - t])
    wrench = np.column_stack([np.sin(t), np.cos(t), -5.0 - t, 0.1 * t, np.zeros(T), np.full(T, 0.02)])
    q = np.column_stack([np.sin(t + k) for k in range(3)])
    qd = np.column_stack([np.cos(t + k) for k in range(3)])
    zeros = np.zeros((T, 3))
    return sim.Rollout(t, q, qd, pose, wrench, zeros, zeros, np.zeros((T, 3), bool), np.zeros((T, 3), bool),
                       success=True, metrics={"final_error_m": 0.004}, real_time_factor=float("inf")), angle


def test_a_rollout_becomes_a_demonstration():
    rollout, angle = _rollout()
    demo = rollout_to_demonstration(rollout, joint_names=["a1", "a2", "a3"])
    assert demo.x.shape == (T, 7) and demo.force.shape == (T, 6) and demo.q.shape == (T, 3)
    np.testing.assert_array_equal(demo.x[:, :3], rollout.x)
    # one continuous quaternion branch: (0, 0, sin θ/2, cos θ/2), qw going negative past θ = π, no sign jump
    np.testing.assert_allclose(demo.x[:, 3:], np.column_stack([np.zeros((T, 2)), np.sin(angle / 2), np.cos(angle / 2)]),
                               atol=1e-12)
    np.testing.assert_array_equal(demo.force, rollout.wrench)
    assert demo.columns["q"] == ("a1", "a2", "a3") and demo.columns["x"][3:] == ("qx", "qy", "qz", "qw")
    assert demo.meta["rollout"]["success"] is True and demo.meta["rollout"]["final_error_m"] == 0.004
    assert demo.meta["rollout"]["real_time_factor"] is None  # inf is not JSON
    assert rollout_to_demonstration(rollout, orientation=False).x.shape == (T, 3)


def test_the_bag_reads_back_as_the_rollout(tmp_path):
    rollout, _ = _rollout()
    path = write_rollout_bag(rollout, tmp_path / "run_bag", joint_names=["a1", "a2", "a3"], meta={"skill": "wipe"})
    assert st.io.detect_format(path) == "rosbag2"
    (demo,) = st.load(path)
    expected = rollout_to_demonstration(rollout, joint_names=["a1", "a2", "a3"], meta={"skill": "wipe"})
    assert demo.name == "rollout" and demo.meta == expected.meta
    np.testing.assert_allclose(demo.t, rollout.t, rtol=0, atol=1e-9)  # on ROS's 1 ns grid
    for key in ("q", "qd", "x", "force"):
        np.testing.assert_array_equal(getattr(demo, key), getattr(expected, key))


def test_the_bag_holds_standard_ros_messages(tmp_path):
    rollout, angle = _rollout()
    path = write_rollout_bag(rollout, tmp_path / "run_bag", storage="mcap", joint_names=["a1", "a2", "a3"])
    with AnyReader([path]) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        assert topics == {"/joint_states": "sensor_msgs/msg/JointState", "/ee_pose": "geometry_msgs/msg/PoseStamped",
                          "/ee_wrench": "geometry_msgs/msg/WrenchStamped"}
        messages = {topic: [] for topic in topics}
        for connection, stamp, raw in reader.messages():
            messages[connection.topic].append((stamp, reader.deserialize(raw, connection.msgtype)))
    assert all(len(m) == T for m in messages.values())
    stamp, joints = messages["/joint_states"][200]
    assert stamp == 200_000_000 and joints.header.stamp.sec == 0 and joints.header.stamp.nanosec == 200_000_000
    assert list(joints.name) == ["a1", "a2", "a3"]
    np.testing.assert_array_equal(joints.position, rollout.q[200])
    np.testing.assert_array_equal(joints.velocity, rollout.qd[200])
    _, pose = messages["/ee_pose"][250]
    p, o = pose.pose.position, pose.pose.orientation
    np.testing.assert_array_equal([p.x, p.y, p.z], rollout.x[250])
    np.testing.assert_allclose([o.x, o.y, o.z, o.w], [0, 0, np.sin(angle[250] / 2), np.cos(angle[250] / 2)], atol=1e-12)
    _, wrench = messages["/ee_wrench"][10]
    f, tau = wrench.wrench.force, wrench.wrench.torque
    np.testing.assert_array_equal([f.x, f.y, f.z, tau.x, tau.y, tau.z], rollout.wrench[10])


def test_a_simulated_reproduction_exports(tmp_path):
    arm = robots.load("iiwa")
    world = sim.Simulation(sim.Scene({"arm": arm}))
    world.reset()
    target = world.state().q + 0.1
    rollout = sim.run(world, JointImpedance(arm, stiffness=200.0), Reference(q=target), 0.05)
    path = write_rollout_bag(rollout, tmp_path / "iiwa_bag", joint_names=arm.joint_names)
    (demo,) = st.load(path)
    assert demo.q.shape == (50, 7) and demo.x.shape == (50, 7) and demo.force.shape == (50, 6)
    assert demo.columns["q"] == arm.joint_names
    np.testing.assert_array_equal(demo.q, rollout.q)
    np.testing.assert_array_equal(demo.x[:, :3], rollout.x)
    np.testing.assert_allclose(np.linalg.norm(demo.x[:, 3:], axis=1), 1.0, atol=1e-12)
    assert demo.meta["rollout"]["success"] is True and demo.meta["rollout"]["duration_s"] == pytest.approx(0.049)


def test_a_malformed_rollout_is_refused():
    rollout, _ = _rollout()
    bad = sim.Rollout(rollout.t, rollout.q, rollout.qd, rollout.ee_pose[:, :3, :], rollout.wrench, *[None] * 4, True)
    with pytest.raises(ValueError, match=r"rollout\.ee_pose: expected shape \(T, 4, 4\), got shape \(300, 3, 4\)"):
        rollout_to_demonstration(bad)
    skewed = rollout.ee_pose.copy()
    skewed[7, :3, :3] *= 1.1
    bad = sim.Rollout(rollout.t, rollout.q, rollout.qd, skewed, rollout.wrench, *[None] * 4, True)
    with pytest.raises(ValueError, match=r"rotation part of pose 7 is not orthonormal"):
        rollout_to_demonstration(bad)
    with pytest.raises(TypeError, match=r"expected a skilltransfer\.sim\.Rollout .* without 't'"):
        rollout_to_demonstration(object())
