"""``python -m rovhil.hil`` = ``rov-hil``."""

import sys

from rovhil.hil.cli import main

sys.exit(main())
