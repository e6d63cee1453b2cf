"""``python -m asmc``: the ``asmc`` command (`asmc.cli`) without the console script."""
import sys

from asmc.cli import main

if __name__ == "__main__":
    sys.exit(main())
