"""The command-line reference (docs/cli.md), made from the argparse parsers themselves.

    python -m landscape.cli.reference            # rewrites docs/cli.md in a checkout
    python -m landscape.cli.reference --check    # exit 1 when docs/cli.md differs

Rendered from the parsers' actions rather than argparse's help text, whose layout changes
between Python versions; tests/landscape/cli/test_reference.py fails when the file is stale.
"""
from __future__ import annotations

import argparse
import os
import sys

from landscape.cli import COMMANDS, build_parser

HEADER = """# Command-line reference

Every command of `clusters`, with every option, its default and its help text.  This page
is made from the parsers (`python -m landscape.cli.reference`), and the test suite fails
when it differs from them; `clusters COMMAND --help` says the same.

"""


def _flags(action) -> str:
    if not action.option_strings:
        return action.metavar or action.dest.upper()
    flags = ", ".join(action.option_strings)
    if action.nargs == 0:
        return flags
    if action.choices is not None:
        return f"{flags} {{{','.join(map(str, action.choices))}}}"
    return f"{flags} {action.metavar or action.dest.upper()}"


def _usage(name: str, parser) -> str:
    parts = [f"clusters {name}"]
    for a in parser._actions:
        if isinstance(a, argparse._HelpAction):
            continue
        text = _flags(a).split(", ")[-1] if a.option_strings else _flags(a)
        parts.append(text if (a.required or not a.option_strings) and a.nargs != "?" else f"[{text}]")
    return " ".join(parts)


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def markdown() -> str:
    """docs/cli.md as text."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    lines = [HEADER, "| command | what it does |", "|---|---|"]
    lines += [f"| [`{name}`](#clusters-{name}) | {_cell(text)} |" for name, (_, text) in COMMANDS.items()]
    lines.append("")
    for name, p in sub.choices.items():
        lines += [f"## clusters {name}", "", COMMANDS[name][1][0].upper() + COMMANDS[name][1][1:] + ".", "",
                  "```", _usage(name, p), "```", "", "| option | default | help |", "|---|---|---|"]
        for a in p._actions:
            if isinstance(a, argparse._HelpAction):
                continue
            hidden = a.default is None or a.default is False or a.default == argparse.SUPPRESS or a.required
            default = "" if hidden else f"`{a.default}`"
            lines.append(f"| `{_cell(_flags(a))}` | {_cell(default)} | {_cell(a.help or '')} |")
        lines.append("")
    return "\n".join(lines)


def path_in_checkout() -> str:
    return os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "docs",
                        "cli.md")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 when docs/cli.md differs from the parsers")
    args = ap.parse_args(argv)
    path, text = path_in_checkout(), markdown()
    if args.check:
        same = os.path.exists(path) and open(path).read() == text
        print(f"{path} is {'up to date' if same else 'stale: run python -m landscape.cli.reference'}")
        return 0 if same else 1
    with open(path, "w") as f:
        f.write(text)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
