"""The ``vtts`` command line: the top layer, free to import vtts, studies and surrogates.

Each sub-command lives in its own module with a ``register(subparsers)`` function.
Nothing imports this package.
"""

from vtts.cli.main import main

__all__ = ["main"]
