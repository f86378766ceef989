"""One module per CLI command: ``add_arguments(parser)`` and ``run(args) -> int`` (its help text is
in ``verify.cli.COMMANDS``, so that listing the commands imports none of them).

A command module imports at its top only what its options need (no numpy, no reference, no
matplotlib): what measures, derives or draws is imported inside ``run`` (and the functions it
calls), so that ``lieverify CMD --help`` stays light; tests/verify/test_cli_startup.py checks
it. Only derive and claims define options from the symbolic layer (sympy).

Each ``run`` is a thin layer over library functions the tests call directly.
"""
