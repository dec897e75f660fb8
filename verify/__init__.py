"""Certified numeric verification of caging-based grasping, scenarios and the ``caging-verify`` CLI.

Lengths are mm, angles degrees.
"""

from verify.scenario import Scenario, ScenarioError, builtin_scenarios, load_scenario

__all__ = ["Scenario", "ScenarioError", "builtin_scenarios", "load_scenario"]
