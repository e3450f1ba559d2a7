"""``python -m creator_nb.cli`` is ``creator-nb``."""
import sys

from creator_nb.cli.main import main

if __name__ == "__main__":   # Dask's spawned workers import this module again
    sys.exit(main())
