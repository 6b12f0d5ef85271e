import sys

from mogx.collect.command import main

sys.exit(main())
