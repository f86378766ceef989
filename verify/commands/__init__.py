"""One module per CLI command: ``add_arguments(parser)`` and ``run(args) -> int`` (its help text is
in ``verify.cli.COMMANDS``, so that listing the commands imports none of them).

Each ``run`` is a thin layer over library functions the tests call directly.
"""
