"""The test suite, laid out like the packages (docs/layout.md); shared helpers in tests/helpers/."""
