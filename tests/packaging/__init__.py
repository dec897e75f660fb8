"""Tests of what a user expects of the package: version, licence, citation, make targets."""
