from viewinv.cli import main

raise SystemExit(main())
