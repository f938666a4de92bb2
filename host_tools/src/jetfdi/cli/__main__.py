"""``python -m jetfdi.cli``: the jetfdi command."""

import sys

from jetfdi.cli import main

sys.exit(main())
