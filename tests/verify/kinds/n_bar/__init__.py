"""Tests of verify/kinds/n_bar/: n-bar loops and the strap by branch-and-bound."""
