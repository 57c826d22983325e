"""The report layer's error type."""

from planetary_ros.errors import InputError


class ReportError(InputError):
    """A figure or report that cannot be written where asked; the message names the path."""
