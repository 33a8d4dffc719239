from ccpp_tui.cli import main

raise SystemExit(main())
