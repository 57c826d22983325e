"""The bag layer's error type."""

from planetary_ros.errors import InputError


class BagError(InputError):
    """A bag cannot be written or read as asked; the message names the path, topic or type."""
