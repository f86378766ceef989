"""``python -m verify.worker TARGET_SPEC``: serve one target over stdin/stdout.

``python -m`` puts the working directory first on ``sys.path``, so a user's repository holding a
``numpy/`` (or ``reference/``, …) folder would shadow the modules the worker imports. That entry
is moved to the end of the path before anything beyond the standard library is imported: what
is installed comes first, a package of the repository that nothing installed still imports.
The harness starts workers through ``verify.worker.client.module_argv``, which moves the entry
before even ``verify`` is imported (so a ``verify/`` folder cannot shadow it either).
"""

import os
import sys


def working_directory_last_on_path() -> None:
    """Move the entry ``-m`` or ``-c`` put first on ``sys.path`` (the working directory, or
    '') to the end; nothing when ``-P`` or ``PYTHONSAFEPATH`` kept it off."""
    if getattr(sys.flags, "safe_path", False):
        return
    if sys.path and sys.path[0] in ("", os.getcwd()):
        sys.path.append(sys.path.pop(0))


working_directory_last_on_path()

from verify.worker.server import main  # noqa: E402  (after the path is safe)

sys.exit(main())
