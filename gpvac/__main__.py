import sys

from gpvac.cli import main

sys.exit(main())
