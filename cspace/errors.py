"""The one base of every error the product raises on purpose: :class:`CagingError`.

Every exception class of :mod:`cspace`, :mod:`conditions` and :mod:`verify` derives from it, so a
caller (the command line first) tells a refused input or an unavailable question, reported in
one line, from a bug, reported with its traceback. Most are also :class:`ValueError` (bad input).
It is importable as ``verify.CagingError``.
"""

from __future__ import annotations

__all__ = ["CagingError"]


class CagingError(Exception):
    """An error the product raises on purpose: its message names the file, table, key or option at fault."""
