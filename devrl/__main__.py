"""``python -m devrl``: see :mod:`devrl.commands.cli`."""

import sys

from devrl.commands.cli import main

sys.exit(main())
