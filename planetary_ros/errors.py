"""The project's user-facing error type.

An ``InputError`` is a problem with what the user gave (a file, a key, a value), not a bug:
the CLI prints its message as one line and exits with status 2, without a traceback. The
message names the file, key and value it is about.
"""


class InputError(Exception):
    """Bad input named by file, key and value; the CLI reports it in one line (exit 2)."""
