"""The node layer's error type."""

from planetary_ros.errors import InputError


class ParameterError(InputError):
    """A node parameter that cannot be taken; the message names the parameter and value."""
