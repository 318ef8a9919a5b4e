"""`python -m flexarm_sweep SPEC.toml`, the same as the `flexarm-sweep` command."""

import sys

from .cli import main

sys.exit(main())
