"""``python -m verify.worker TARGET_SPEC``: serve one target over stdin/stdout.

``python -m`` puts the working directory first on ``sys.path``, so a user's repository holding a
``numpy/`` (or ``reference/``, …) folder would shadow the modules the worker imports. That entry
is dropped before anything beyond the standard library is imported; a target file is loaded by
its path, and its own imports come from the interpreter's environment and ``PYTHONPATH``. The
harness starts workers through ``verify.worker.client.module_argv``, which drops the entry
before even ``verify`` is imported (so a ``verify/`` folder cannot shadow it either).
"""

import os
import sys


def drop_working_directory_from_path() -> None:
    """Remove the entry ``-m`` or ``-c`` put first on ``sys.path`` (the working directory, or
    ''); nothing when ``-P`` or ``PYTHONSAFEPATH`` kept it off."""
    if getattr(sys.flags, "safe_path", False):
        return
    if sys.path and sys.path[0] in ("", os.getcwd()):
        del sys.path[0]


drop_working_directory_from_path()

from verify.worker.server import main  # noqa: E402  (after the path is safe)

sys.exit(main())
