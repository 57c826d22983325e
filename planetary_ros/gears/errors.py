"""The physics layer's error type."""

from planetary_ros.errors import InputError


class ModelError(InputError):
    """A gear set, profile, sensor or gear-error setting the model cannot run; the message
    names the file and key, or the field, with the value."""
