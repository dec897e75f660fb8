"""Tests of cspace/: geometry and the numba kernels."""
