"""The ``creator-nb`` command line (:mod:`creator_nb.cli.main`): ``convert``, ``app``, ``study``."""
from __future__ import annotations

from creator_nb.cli.main import main

__all__ = ["main"]
