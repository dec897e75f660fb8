"""Bodies on a string in a parallel gripper's jaw window: the jaw-window kind (Eqs. 26-40).

- verifier.py: the Verifier;
- check.py: one tip gap's passage checks;
- plots.py: the jaw window and a sweep's thresholds.

Lengths are mm, angles degrees.
"""

from verify.kinds.string_bodies.verifier import StringBodiesVerifier

__all__ = ["StringBodiesVerifier"]
