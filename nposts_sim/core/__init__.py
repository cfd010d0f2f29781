"""Numba solver core: the explicit penalty multibody method of Wasfy et al. (2011).

Imports numpy and numba only; never ROS, bags or YAML (enforced by a test).
"""
from .errors import SolverInstability, StepTooLarge

__all__ = ["SolverInstability", "StepTooLarge"]
