"""Tests of the command line (verify/cli.py, verify/report.py): options, errors, JSON documents."""
