"""Ending a test's child process: a signal, a bounded wait, and where it hangs if it does not end.

The children run with ``PYTHONFAULTHANDLER=1``; one that has not ended in time gets SIGABRT, which
makes it print every thread's stack on stderr, and the test fails with that text.
"""

import signal
import subprocess


def finish(proc: subprocess.Popen, timeout: float, what: str = "") -> tuple[str, str]:
    """Wait up to ``timeout`` s for ``proc`` to end: (stdout, stderr). If it does not, fail with
    its stacks (``what``: how the wait began, for the message)."""
    try:
        return proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGABRT)
        try:
            out, err = proc.communicate(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
        raise AssertionError(f"process {proc.args} did not end within {timeout} s{what}:\n"
                             f"{(err or out or '')[-6000:]}") from None


def stop(proc: subprocess.Popen, sig=signal.SIGINT, timeout: float = 20) -> tuple[int, str, str]:
    """Send ``sig`` (if it still runs) and :func:`finish`: (exit status, stdout, stderr)."""
    if proc.poll() is None:
        proc.send_signal(sig)
    out, err = finish(proc, timeout, f" after {sig!r}")
    return proc.returncode, out, err
