"""Position IK on a subset of the joints (robots.ik.position_ik_on_joints)."""

import numpy as np
import pytest


def test_position_ik_on_joints_moves_only_the_chosen_joints():
    from skilltransfer.robots import load, position_ik_on_joints

    arm = load("baxter_right")
    joints = [0, 1, 3]
    target = arm.fk(arm.home)[:3, 3] + np.array([0.03, -0.04, -0.05])
    q = position_ik_on_joints(arm, target, arm.home, joints)
    assert np.linalg.norm(arm.fk(q)[:3, 3] - target) < 1e-7
    others = [j for j in range(arm.n_joints) if j not in joints]
    np.testing.assert_array_equal(q[others], arm.home[others])
    with pytest.raises(RuntimeError, match="out of reach of joints \\[0, 1, 3\\]"):
        position_ik_on_joints(arm, target + np.array([5.0, 0.0, 0.0]), arm.home, joints)
