"""``python -m sandbox``: see sandbox/cli.py."""

import sys

try:
    from .cli import main
except KeyboardInterrupt:  # Ctrl-C while numpy and pymunk load: nothing has started yet
    print("sandbox: interrupted before anything started", file=sys.stderr)
    raise SystemExit(130) from None

raise SystemExit(main())
