"""Certified numeric verification of caging-based grasping, scenarios and the ``caging-verify`` CLI.

Lengths are mm, angles degrees. :func:`check` and :func:`sweep` take shapely geometry and a hand
(:mod:`verify.api`); :class:`Scenario` is a scenario file's content; :class:`CagingError` is the base
of every error the product raises on purpose. Importing :mod:`verify` loads
no verifier: ``check``, ``sweep`` and ``__version__`` are imported on first use.
"""

from cspace.errors import CagingError
from verify.scenario import Scenario, ScenarioError, builtin_scenarios, load_scenario

__all__ = [
    "__version__",
    "check",
    "sweep",
    "CagingError",
    "Scenario",
    "ScenarioError",
    "builtin_scenarios",
    "load_scenario",
]


def __getattr__(name: str):
    if name in ("check", "sweep"):
        from verify import api

        return getattr(api, name)
    if name == "__version__":
        from verify._version import __version__

        return __version__
    raise AttributeError(f"module 'verify' has no attribute {name!r}")
