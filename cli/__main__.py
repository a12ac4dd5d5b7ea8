import sys

from toon25d.main import main

sys.exit(main())
