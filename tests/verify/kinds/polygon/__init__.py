"""Tests of verify/kinds/polygon/: rigid polygons with soft parts over (x, y, theta)."""
