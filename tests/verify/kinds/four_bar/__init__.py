"""Tests of verify/kinds/four_bar/: the four-bar loop over (x, y, theta, phi)."""
