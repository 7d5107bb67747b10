"""Fixtures of the library tests."""

import pytest
from library_skills import make_skill


@pytest.fixture(scope="session")
def skill():
    """A DMP skill named reach-dmp (task reach, robot iiwa), learned on two synthetic demonstrations."""
    return make_skill()
