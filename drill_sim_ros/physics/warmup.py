"""Compiling a configuration's kernels before a run, with a notice when that takes long.

numba compiles the step loop a configuration needs on its first call (seconds to tens of
seconds for each new drive model and friction shape; docs/performance.md has the measured
cold starts) and loads it from its disk cache on every later one. A run that starts with
that compile looks hung; ``compile_kernels`` does it up front and calls ``notice`` once if
it is still going after ``after`` seconds, so the command line and the rig can say what is
happening.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from .config import RigConfig
from .model import RigModel

NOTICE_AFTER = 2.0  # s: a compile longer than this is announced
NOTICE = ("compiling the physics kernels for this configuration (numba; the first run "
          "of a drive model and friction shape only, cached afterwards) ...")


def compile_kernels(config: RigConfig, notice: Callable[[str], object] | None = None,
                    after: float = NOTICE_AFTER) -> float:
    """Step a throwaway model of ``config`` once, which compiles (or loads from numba's
    cache) every kernel a run of it calls; ``notice(NOTICE)`` from a timer thread if that
    has not ended after ``after`` s. Returns the wall time it took, s."""
    timer = None
    if notice is not None:
        timer = threading.Timer(after, notice, args=(NOTICE,))
        timer.daemon = True
        timer.start()
    start = time.perf_counter()
    try:
        RigModel(config).run(1)
    finally:
        if timer is not None:
            timer.cancel()
    return time.perf_counter() - start
