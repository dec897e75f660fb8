"""Tests of verify/: verdicts, sweeps, scenarios, design, the API."""
