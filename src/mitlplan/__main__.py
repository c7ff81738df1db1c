"""``python -m mitlplan``: the same command line as the ``mitlplan`` script (:mod:`mitlplan.cli`)."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
