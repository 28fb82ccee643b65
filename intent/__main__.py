"""``python -m intent``: the command line of :mod:`intent.cli`."""
import sys

from intent.cli import main

if __name__ == "__main__":
    sys.exit(main())
