"""The one exception type for bad user input: the CLI turns it into a one-line message and exit status 2."""


class InputError(ValueError):
    """Bad input from the user (a parameter, a composition, a file)."""
