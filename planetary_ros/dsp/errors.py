"""The signal-processing layer's error types."""

from planetary_ros.errors import InputError


class SignalError(InputError):
    """Signals or analysis settings that cannot be processed as asked (a rate, a window, a
    channel the analysis needs); the message names the field or channel and the value."""


class WindowError(SignalError):
    """One window of otherwise good signals that cannot be judged (an encoder at a
    standstill, edges that do not cover the window, too few samples): the streaming analyser
    counts such a window and goes on, where any other error is the input's and stops it."""
