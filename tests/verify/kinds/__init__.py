"""Tests of verify/kinds/: each object kind's verifier, and kinds against each other."""
