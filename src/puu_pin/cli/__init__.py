"""The ``puu-pin`` command line: :mod:`puu_pin.cli.main` and one module per subcommand.

Nothing is re-exported here: the entry point is ``puu_pin.cli.main:main`` (a name ``main`` here
would shadow that module).
"""
