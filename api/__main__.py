import sys

from toon25d.cli.main import main

sys.exit(main())
