"""One module per object kind, each filling in :class:`verify.interface.Verifier`.

- :mod:`verify.kinds.polygon`: rigid polygons with a soft part among disc fingers, (x, y, theta);
- :mod:`verify.kinds.four_bar`: the four-bar loop, (x, y, theta, phi);
- :mod:`verify.kinds.n_bar`: loops of n equal links and the strap, by branch-and-bound;
- :mod:`verify.kinds.string_bodies`: bodies on a string in a parallel gripper's jaw window.

The registry (:data:`verify.interface.KINDS`) imports them on first use.
"""
