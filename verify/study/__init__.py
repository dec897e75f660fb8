"""Design studies: many variants of one scenario, computed on dask.distributed, one Parquet row each.

- :mod:`verify.study.schema`: the study file (TOML), validated in one place;
- :mod:`verify.study.runner`: the points, their computation on a cluster, the report;
- :mod:`verify.study.store`: the Parquet dataset, written as points finish and resumable.

Format in ``docs/studies.md``; lengths are mm, angles degrees. Needs the optional extra ``[study]``.
"""

from verify.study.runner import (
    VOLATILE_COLUMNS,
    Point,
    Study,
    StudyInterrupted,
    StudyReport,
    compute_point,
    load_study,
    product_version,
    results_lines,
    row_schema,
    run_study,
    study_brackets,
    study_points,
)
from verify.study.schema import StudyError

__all__ = [
    "Study",
    "Point",
    "StudyInterrupted",
    "StudyReport",
    "StudyError",
    "load_study",
    "study_points",
    "compute_point",
    "run_study",
    "row_schema",
    "study_brackets",
    "VOLATILE_COLUMNS",
    "product_version",
    "results_lines",
]
