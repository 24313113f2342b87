"""The compiled fast path: the vehicle diagram's sub-step as one numba kernel.

``Simulator(diagram, step_ns, engine="numba")`` (:mod:`eco_sim.framework.simulator`) runs its
``advance`` in a kernel generated from the same diagram (:mod:`eco_sim.fast.kernel`): states,
modes and signals as floats, parameters in one array, the blocks' equations as compiled functions
(:mod:`eco_sim.fast.functions`). Initialisation, ``refresh_outputs`` and the report ports stay on
the Python path, which remains the reference: the kernel gives its numbers bit for bit.

A diagram with a block the kernel does not cover runs on the Python path instead, and says so
(:class:`FastPathUnavailable` names the block; the simulator warns once and records
``engine == "python"``).

numba's on-disk cache lives in ``NUMBA_CACHE_DIR`` (default
``<repository>/.cache/numba/<fingerprint of the sources>``, :func:`fingerprint`): the first process
compiles each diagram shape once (about 20 s), later ones load it (under a second).
"""

from __future__ import annotations

import os


def fingerprint() -> str:
    """A hash of every source file the compiled code is made from (this package and the models)
    and of numba's version. numba's cache checks a cached function against its own file only, not
    against the functions it calls and writes in, so the cache lives in a folder of this
    fingerprint: a change to a model or to the kernel's code compiles afresh (never a stale
    kernel)."""
    import hashlib
    from importlib import metadata
    from pathlib import Path
    here = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(list(here.glob("*.py")) + list((here.parent / "models").glob("*.py"))):
        h.update(path.name.encode() + b"\0" + path.read_bytes())
    try:
        h.update(metadata.version("numba").encode())
    except metadata.PackageNotFoundError:
        pass
    return h.hexdigest()[:16]


def numba_cache_dir() -> str:
    """Where numba caches compiled kernels: ``NUMBA_CACHE_DIR`` if set, else
    ``<repository>/.cache/numba/<fingerprint>`` (set before numba is imported)."""
    d = os.environ.get("NUMBA_CACHE_DIR")
    if not d:
        from eco_sim.executor.run_config import repo_root
        d = str(repo_root() / ".cache" / "numba" / fingerprint())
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
