"""``python -m planetary_ros``: the same as the ``planetary-rig`` command."""

import sys

from planetary_ros.cli import main

sys.exit(main())
