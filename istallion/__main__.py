"""`python -m istallion`: the same as the `istallion` command."""
import sys

from . import main

sys.exit(main())
