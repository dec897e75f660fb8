"""The four-bar closed loop around two fingers: the (x, y, theta, phi) kind (Eqs. 23-25).

- verifier.py: the Verifier;
- check.py: the 4D grid check and its refinement, with witnesses;
- plots.py: the loop's witness configurations.

Lengths are mm, angles degrees.
"""

from verify.kinds.four_bar.verifier import FourBarVerifier

__all__ = ["FourBarVerifier"]
