"""``python -m fuzzygk.cli``: the ``fuzzygk`` command."""

import sys

from fuzzygk.cli import console

sys.exit(console())
