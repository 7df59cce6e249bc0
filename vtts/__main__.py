import sys

from vtts.cli.main import main

sys.exit(main())
