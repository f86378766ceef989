"""One module per CLI command: ``help``, ``add_arguments(parser)`` and ``run(args) -> int``.

Each ``run`` is a thin layer over library functions the tests call directly.
"""
