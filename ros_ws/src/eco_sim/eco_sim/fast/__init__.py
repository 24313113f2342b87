"""The compiled fast path: the vehicle diagram's sub-step as one numba kernel.

``Simulator(diagram, step_ns, engine="numba")`` (:mod:`eco_sim.framework.simulator`) runs its
``advance`` in a kernel generated from the same diagram (:mod:`eco_sim.fast.kernel`): states,
modes and signals as floats, parameters in one array, the blocks' equations as compiled functions
(:mod:`eco_sim.fast.functions`). Initialisation, ``refresh_outputs`` and the report ports stay on
the Python path, which remains the reference: the kernel gives its numbers bit for bit.

A diagram with a block the kernel does not cover runs on the Python path instead, and says so
(:class:`FastPathUnavailable` names the block; the simulator warns once and records
``engine == "python"``).

numba's on-disk cache lives in ``NUMBA_CACHE_DIR`` (default ``<repository>/.cache/numba``): the
first process compiles each diagram shape once (a few seconds), later ones load it.
"""

from __future__ import annotations

import os


def numba_cache_dir() -> str:
    """Where numba caches compiled kernels (``NUMBA_CACHE_DIR``; set before numba is imported)."""
    d = os.environ.get("NUMBA_CACHE_DIR")
    if not d:
        from eco_sim.executor.run_config import repo_root
        d = str(repo_root() / ".cache" / "numba")
        os.environ["NUMBA_CACHE_DIR"] = d
    return d


numba_cache_dir()

ENGINES = ("python", "numba")


class FastPathUnavailable(RuntimeError):
    """The compiled path cannot run this diagram (numba missing or a block without a compiled
    form); the message says which."""


def available() -> str | None:
    """None when numba imports, else why not."""
    try:
        import numba  # noqa: F401
    except ImportError as e:
        return f"numba is not installed ({e}); requirements/fast.txt pins it"
    return None


def compile_runner(sim):
    """A :class:`~eco_sim.fast.runner.FastRunner` for ``sim``'s diagram, or
    :class:`FastPathUnavailable`."""
    why = available()
    if why:
        raise FastPathUnavailable(why)
    from eco_sim.fast.layouts import Unsupported
    from eco_sim.fast.runner import FastRunner
    try:
        return FastRunner(sim)
    except Unsupported as e:
        raise FastPathUnavailable(str(e)) from None
