"""``python -m sandbox``: see sandbox/cli.py."""

from .cli import main

raise SystemExit(main())
