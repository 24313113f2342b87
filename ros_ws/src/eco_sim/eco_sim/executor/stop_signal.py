"""SIGINT and SIGTERM as a request to stop, read by the program's main loop.

A Python signal handler runs between two bytecodes of the main thread, wherever it happens to
be. An exception raised there (the usual ``KeyboardInterrupt``) can land inside a finalizer
(``__del__`` of an rclpy ``Future``, of a message, of a socket), where Python prints
"Exception ignored" and drops it: the program keeps running and never ends. Under load this
happens. So the first signal only sets a flag; every loop of ours reads it at least every 0.2 s
and tears down in ``finally``. A second signal raises ``KeyboardInterrupt``, a person's way out
if something blocks.
"""
from __future__ import annotations

import contextlib
import signal
import threading
from typing import Callable, Iterator

_requested = threading.Event()
_name = {"signal": None}
_callbacks: list[Callable[[], None]] = []
_repeat_raises = {"on": True}


def _on_signal(signum, frame) -> None:
    if _requested.is_set():
        if _repeat_raises["on"]:
            raise KeyboardInterrupt(signal.Signals(signum).name)
        return
    _name["signal"] = signal.Signals(signum).name
    _requested.set()
    for f in _callbacks:
        f()


def install(on_request: Callable[[], None] | None = None, repeat_raises: bool = True) -> None:
    """SIGINT and SIGTERM set the stop flag from now on (the flag is cleared); ``on_request``
    (which must not raise) also runs on the first one, e.g. to tell a run loop to end.
    ``repeat_raises=False``: a second signal changes nothing (for a program whose every wait
    reads the flag, such as the sim, which then always ends at a step boundary)."""
    _requested.clear()
    _repeat_raises["on"] = repeat_raises
    _name["signal"] = None
    _callbacks[:] = [on_request] if on_request is not None else []
    signal.signal(signal.SIGINT, _on_signal)
    signal.signal(signal.SIGTERM, _on_signal)


@contextlib.contextmanager
def handled(on_request: Callable[[], None] | None = None, repeat_raises: bool = True) -> Iterator[None]:
    """:func:`install` for the ``with`` block, the previous handlers restored after it (for a
    ``main`` that may run inside another program, e.g. a test)."""
    previous = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    install(on_request, repeat_raises)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous[0])
        signal.signal(signal.SIGTERM, previous[1])
        _requested.clear()


def ignore() -> None:
    """Ignore both signals: the program is tearing down and must not be interrupted."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def requested() -> bool:
    """True once SIGINT or SIGTERM came."""
    return _requested.is_set()


def signal_name() -> str | None:
    """'SIGINT' or 'SIGTERM' once one came, else None."""
    return _name["signal"]
