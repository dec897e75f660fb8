"""Tests of conditions/: the paper's closed forms."""
