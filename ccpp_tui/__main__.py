"""``python -m ccpp_tui``: the same as the ``ccpp-tui`` command."""

from ccpp_tui.cli import main

raise SystemExit(main())
