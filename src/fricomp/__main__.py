"""``python -m fricomp``: the same as the ``fricomp`` command."""
import sys

from fricomp.cli import main

sys.exit(main())
