"""``python -m recla``: the ``recla`` command."""

import sys

from recla.cli.main import main

sys.exit(main())
