"""The project's user-facing error type and its message format.

An ``InputError`` is a problem with what the user gave (a file, a key, a value), not a bug:
the CLI and the nodes print its message as one line and exit with status 2, without a
traceback. The message says where (the file and key, the option or the parameter), the
value found there, and why it is refused: ``where: value: why``. :meth:`InputError.at`
writes that format; each layer derives its own error class from this one.
"""

from __future__ import annotations

#: The exit status of bad input, for the CLI and the nodes alike.
EXIT_USAGE = 2


class InputError(ValueError):
    """Bad input named by where it is, its value and why; reported in one line (exit 2)."""

    @classmethod
    def at(cls, where: str, value: object, why: str) -> InputError:
        """The error ``where: value: why`` (the value as Python writes it: strings quoted)."""
        return cls(f"{where}: {value!r}: {why}")


def not_text(where: object, exc: UnicodeDecodeError) -> str:
    """The line for bytes that should be UTF-8 text and are not: where, and the first byte
    that is not (a binary file given as a config, a flipped bit in a bag's schema)."""
    bad = exc.object[exc.start : exc.start + 1]
    return f"{where}: not UTF-8 text (byte {exc.start} is 0x{bad.hex() or '??'})"
