"""Ctrl-C, remembered: the SIGINT handler of ``python -m pipeline`` and the check that a swallowed one still stops.

A C extension can swallow the KeyboardInterrupt the handler raises. CasADi's SWIG layer, interrupted while it
converts numpy arguments, either raises something else without a cause (NotImplementedError("Wrong number or
type of arguments")) or takes the exception as "this overload does not match" and goes on with the next one:
the stage runs to its end. The flag set here identifies the first case (``pipeline.__main__``) and stops the
second (:func:`check`, before a stage's result enters the cache and after the run). Python itself swallows it
where it cannot propagate (a weakref callback or ``__del__`` that the garbage collector runs): :func:`unraisable`
keeps that one from printing a traceback beside the one-line error.
"""
from __future__ import annotations

import signal
import sys
from types import FrameType
from typing import Any

SIGNALS: list[int] = []
"""The SIGINTs received in this process (cleared by in-process test runs)."""


def on_sigint(signum: int, frame: FrameType | None) -> None:
    """Remember the Ctrl-C, then raise KeyboardInterrupt as Python's default handler does."""
    SIGNALS.append(signum)
    signal.default_int_handler(signum, frame)


def unraisable(info: Any) -> None:
    """``sys.unraisablehook``: a KeyboardInterrupt Python could not raise is already in :data:`SIGNALS` (the run
    stops at the next :func:`check`), so it is not printed; any other unraisable exception is, as by default."""
    if not (info.exc_type is not None and issubclass(info.exc_type, KeyboardInterrupt)):
        sys.__unraisablehook__(info)


def check() -> None:
    """KeyboardInterrupt if a Ctrl-C arrived, whether or not its exception got out of the code it hit."""
    if SIGNALS:
        raise KeyboardInterrupt
