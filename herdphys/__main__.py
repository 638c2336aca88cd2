from herdphys.cli import main

raise SystemExit(main())
