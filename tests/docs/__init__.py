"""Tests of README.md and docs/: shown outputs, figures, notebooks, the layout."""
