"""``python -m verify.worker TARGET_SPEC``: serve one target over stdin/stdout."""

import sys

from verify.worker.server import main

sys.exit(main())
