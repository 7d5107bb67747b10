"""Small real skills for the library tests: a DMP learned on a synthetic reach in a few milliseconds."""

from dataclasses import replace

import numpy as np

import skilltransfer as st
from skilltransfer.skills import learn


def make_skill(name="reach-dmp", task="reach", robot="iiwa", created_at="2026-01-05T10:00:00+00:00", fit_rmse=None,
               n_basis=12, seed=0):
    """A DMP skill on two synthetic demonstrations; ``seed`` shifts them, so different seeds differ in content."""
    t = np.linspace(0.0, 1.0, 80)
    s = 10 * t**3 - 15 * t**4 + 6 * t**5
    demos = st.DemoSet([st.Demonstration(t=t, x=np.column_stack([0.3 * s + 0.01 * (i + seed), 0.1 * np.sin(np.pi * t)]),
                                         name=f"demo{i}", meta={"units": {"x": "m"}}) for i in range(2)])
    skill = learn(demos, "dmp", name=name, task=task, robot=robot, source=f"synthetic-{seed}.h5", n_basis=n_basis)
    metrics = dict(skill.metrics) if fit_rmse is None else dict(skill.metrics, fit_rmse=fit_rmse)
    return replace(skill, created_at=created_at, metrics=metrics)
