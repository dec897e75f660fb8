"""Tests of verify/kinds/string_bodies/: bodies on a string in the jaw window."""
