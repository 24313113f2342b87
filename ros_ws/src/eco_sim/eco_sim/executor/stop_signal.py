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
#: The signal that came, the callback of install() and whether a repeat raises.
_state: dict = {"signal": None, "on_request": None, "repeat_raises": True}


def _on_signal(signum, frame) -> None:
    if _requested.is_set():
        if _state["repeat_raises"]:
            raise KeyboardInterrupt(signal.Signals(signum).name)
        return
    _state["signal"] = signal.Signals(signum).name
    _requested.set()
    if _state["on_request"] is not None:
        _state["on_request"]()


def install(on_request: Callable[[], None] | None = None, repeat_raises: bool = True) -> None:
    """SIGINT and SIGTERM set the stop flag from now on (the flag is cleared); ``on_request``
    (which must not raise) also runs on the first one, e.g. to tell a run loop to end.
    ``repeat_raises=False``: a second signal changes nothing (for a program whose every wait
    reads the flag, such as the sim, which then always ends at a step boundary)."""
    _requested.clear()
    _state.update(signal=None, on_request=on_request, repeat_raises=repeat_raises)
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
    return _state["signal"]


def raise_if_requested() -> None:
    """Raise ``KeyboardInterrupt`` here, in the caller's own code, once the flag is set: for a
    loop whose caller ends on ``KeyboardInterrupt`` (a sweep's wait for results)."""
    if _requested.is_set():
        raise KeyboardInterrupt(_state["signal"])


@contextlib.contextmanager
def sigterm_as_ctrl_c() -> Iterator[None]:
    """SIGTERM raises ``KeyboardInterrupt`` as Ctrl-C does, for the ``with`` block: for a program
    of computation alone (``eco-sim run``, ``eco-game par``), which may stop anywhere, losing only
    its own work; the previous handler is restored after it."""
    previous = signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
