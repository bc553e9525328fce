"""docs/cli.md is what the parsers say: it cannot go stale."""
import os

from landscape.cli import COMMANDS
from landscape.cli.reference import markdown, path_in_checkout


def test_the_cli_reference_is_made_from_the_parsers():
    path = path_in_checkout()
    assert os.path.exists(path), "docs/cli.md is missing: python -m landscape.cli.reference"
    assert open(path).read() == markdown(), "docs/cli.md is stale: run python -m landscape.cli.reference"


def test_the_reference_lists_every_command_and_option():
    text = markdown()
    from landscape.cli import build_parser
    import argparse
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        assert f"## clusters {name}" in text
        for a in p._actions:
            for flag in a.option_strings:
                if flag not in ("-h", "--help"):
                    assert flag in text, (name, flag)
    assert set(sub.choices) == set(COMMANDS)
