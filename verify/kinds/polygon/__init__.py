"""Rigid polygons with a soft part among fingers: the (x, y, theta) kind (Eqs. 1-10).

- verifier.py: the Verifier: checks, settling, memory of nearby settings, capabilities;
- check.py: one setting's grid check (whole grid, a window, on demand from q_obj);
- refine.py: adaptive refinement of mixed cells and the CEGAR loop;
- energy.py: certified escape energy under gravity;
- pose.py: the pose tolerance around q_obj;
- ompl.py: an independent escape search with OMPL (optional extra [ompl]);
- plots.py: theta slices and escape filmstrips.

Lengths are mm, angles degrees.
"""

from verify.kinds.polygon.verifier import REFINEMENT_MAX_CELLS, PolygonVerifier

__all__ = ["PolygonVerifier", "REFINEMENT_MAX_CELLS"]
