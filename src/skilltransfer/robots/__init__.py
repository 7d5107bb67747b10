"""Robot models: the book's arms (iiwa, Baxter, Panda, NAO) and any MJCF/URDF file.

``load(name, ee=...)`` gives a :class:`RobotModel` with forward kinematics, the Jacobian, damped
least-squares IK (5.16), the mass matrix and bias/gravity torques (7.22), all computed on the
model's own MuJoCo data and never the simulator's.
"""

from .ik import IKResult, damped_pinv, pose_error, position_ik_on_joints, rotation_vector, solve_ik
from .model import RobotModel
from .registry import BUILTIN, load, model_file, names
from .tools import TOOLS, Tool

__all__ = ["BUILTIN", "IKResult", "RobotModel", "TOOLS", "Tool", "damped_pinv", "load", "model_file",
           "names", "pose_error", "position_ik_on_joints", "rotation_vector", "solve_ik"]
