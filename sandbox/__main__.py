"""``python -m sandbox``: see sandbox/cli.py."""

import signal
import sys

try:
    from .cli import main
except KeyboardInterrupt:  # Ctrl-C while numpy and pymunk load: nothing has started yet
    print("sandbox: interrupted before anything started", file=sys.stderr)
    raise SystemExit(130) from None

code = main()
# the command is over (its one line said so): a Ctrl-C or SIGTERM pressed again while the
# process exits changes nothing, and must not turn 130 into a death by signal
signal.signal(signal.SIGINT, signal.SIG_IGN)
signal.signal(signal.SIGTERM, signal.SIG_IGN)
raise SystemExit(code)
