"""Helpers shared by the tests (not tests themselves): paths, shapes, references.

- :data:`REPO` and :data:`DATA`: the repository's root and ``tests/data/``, wherever a test file lies;
- :mod:`tests.helpers.shapes`: the paper's shapes, discs, C-rings, fingers and seeded random polygons;
- :mod:`tests.helpers.naive`: slow, obviously-correct references for the kernels;
- :mod:`tests.helpers.toy_verifier`: a verifier whose truth is a formula.
"""

from pathlib import Path

#: The repository's root (the folder holding pyproject.toml).
REPO = Path(__file__).resolve().parents[2]
#: The tests' data files.
DATA = REPO / "tests" / "data"

__all__ = ["REPO", "DATA"]
