"""Loops of n links and the strap: the branch-and-bound kind.

- verifier.py: the Verifier;
- setting.py: one opening's searches, their memory across a sweep, the perimeter bound.

Lengths are mm, angles degrees.
"""

from verify.kinds.n_bar.verifier import NBarVerifier

__all__ = ["NBarVerifier"]
