"""Entry point: builds the parser from the sub-command modules."""

from __future__ import annotations

import argparse
import importlib
import sys

# sub-command modules, each with register(subparsers); a missing one is skipped
_COMMANDS = ("simulate", "study", "surrogate", "report", "design")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vtts",
        description="Vehicle–track transition dynamics and rail-clip fatigue workbench.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in _COMMANDS:
        try:
            module = importlib.import_module(f"vtts.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"vtts.cli.{name}":
                raise
            continue
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
