"""Physics checks of analytic grasps: immobilizing finger grasps and parallel-jaw grasps."""

from cagesim.checks.grasp_check import GraspCheck, check_grasp

__all__ = ["GraspCheck", "check_grasp"]
