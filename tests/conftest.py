import pathlib
import sys

# The test helpers (factory.py) sit next to the tests; pytest's rootdir
# insertion puts this folder on sys.path for them.
HERE = pathlib.Path(__file__).parent
REPO = HERE.parent
