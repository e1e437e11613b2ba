"""``python -m fricomp``: the same as the ``fricomp`` command."""

import sys

from fricomp.cli import main

if __name__ == "__main__":  # not on import (the API reference's autosummary imports every module)
    sys.exit(main())
