"""``python -m creator_nb.cli`` is ``creator-nb``."""
import sys

from creator_nb.cli.main import main

sys.exit(main())
