"""Errors shared across the layers (internal: the lowest module, importing nothing of fricomp).

:class:`UsageError` is raised where a user error is found (the command line's
arguments, a study's options, an output path) and reported by ``fricomp.cli.main``
as one line with exit status 2; it lives here so that the modules below the CLI can
raise it without importing the CLI.
"""

from __future__ import annotations

__all__ = ["UsageError"]


class UsageError(Exception):
    """A user error to report in one line (exit status 2)."""
