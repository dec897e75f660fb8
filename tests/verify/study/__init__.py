"""Tests of verify/study/: design studies on dask.distributed."""
