"""``python -m afsmc.cli``: the ``afsmc`` command."""

import sys

from afsmc.cli import main

sys.exit(main())
