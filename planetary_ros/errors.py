"""The project's user-facing error types and the message format of bad input.

An ``InputError`` is a problem with what the user gave (a file, a key, a value), not a bug:
the CLI and the nodes print its message as one line and exit with status 2, without a
traceback. The message has one format, ``where: value: why``: where it is (the file and
key, a field of a library call), the value found there, and why it is refused.
:meth:`InputError.at` writes that format and keeps the three parts, so that a layer above
can say where in its own words: a library names the field it was given
(``sample_rate_hz``), and the CLI reports the option the user typed (``--sample-rate``,
:meth:`InputError.renamed`), a node its parameter. Each package derives its own error class
from this one (``ModelError``, ``SignalError``, ``MessageError``, ``BagError``, ``RunError``,
``ReportError``, ``ParameterError``). An :class:`AbortedError` is a command that could not
finish for a reason outside its input (a worker process killed under it): one line too,
with exit status 1.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import PurePath

#: The exit status of bad input, for the CLI and the nodes alike.
EXIT_USAGE = 2
#: The exit status of a command that could not finish for a reason outside its input (a
#: worker process killed under it).
EXIT_FAILED = 1
#: The value of an error about something missing (:meth:`InputError.of`).
_MISSING = object()


def shown(value: object) -> str:
    """A value as the error line shows it: strings and paths quoted, a whole float without
    its ``.0`` (``25600``), every other number exactly as Python writes it (``1e-300``), a
    numpy scalar as the number it holds."""
    if type(value).__module__ == "numpy" and getattr(value, "ndim", None) == 0:
        value = value.item()  # np.float64(5.5) as 5.5; numpy is not imported here for it
    if isinstance(value, PurePath):
        return repr(str(value))
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


class InputError(ValueError):
    """Bad input named by where it is, its value and why; reported in one line (exit 2).

    Attributes:
        where, value, why: the parts of an error made by :meth:`at` (``where`` is "" for
            one made from a finished message, which cannot be renamed).
    """

    where: str = ""
    value: object = None
    why: str = ""

    @classmethod
    def at(cls, where: str, value: object, why: str) -> InputError:
        """The error ``where: value: why`` (the value as :func:`shown` writes it)."""
        return cls._of_parts(where, value, why)

    @classmethod
    def of(cls, where: str, why: str) -> InputError:
        """The error ``where: why``, of something missing rather than a value refused."""
        return cls._of_parts(where, _MISSING, why)

    @classmethod
    def _of_parts(cls, where: str, value: object, why: str) -> InputError:
        shown_value = "" if value is _MISSING else f"{shown(value)}: "
        err = cls(f"{where}: {shown_value}{why}")
        err.where, err.value, err.why = where, value, why
        return err

    def renamed(self, where: str) -> InputError:
        """The same error said of ``where`` (an option, a parameter) instead of the field
        it was raised for; itself where it has no parts."""
        if not self.where:
            return self
        err = type(self)._of_parts(where, self.value, self.why)
        err.__cause__ = self.__cause__
        return err


class AbortedError(RuntimeError):
    """A command that could not finish for a reason outside its input (a worker process
    killed, by the kernel's out-of-memory killer or by hand): said in one line, what to do
    about it included, with exit status 1, not a traceback."""


@contextmanager
def named_as(names: Mapping[str, str]) -> Iterator[None]:
    """Report an :class:`InputError` raised for a field in ``names`` under its name there
    (``{"sample_rate_hz": "--sample-rate"}``): one rule for the library's words, and the
    command line or the node says where the user typed the value."""
    try:
        yield
    except InputError as exc:
        if exc.where in names:
            raise exc.renamed(names[exc.where]) from exc.__cause__
        raise


def not_text(where: object, exc: UnicodeDecodeError) -> str:
    """The line for bytes that should be UTF-8 text and are not: where, and the first byte
    that is not (a binary file given as a config, a flipped bit in a bag's schema)."""
    bad = exc.object[exc.start : exc.start + 1]
    return f"{where}: not UTF-8 text (byte {exc.start} is 0x{bad.hex() or '??'})"
