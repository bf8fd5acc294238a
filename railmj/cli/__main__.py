"""``python -m railmj.cli``: the same as the ``railmj`` command."""

import sys

from railmj.cli.main import main

sys.exit(main())
