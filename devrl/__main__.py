"""``python -m devrl``: see :mod:`devrl.cli`."""

import sys

from devrl.cli import main

sys.exit(main())
