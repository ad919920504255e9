"""Shared test set-up: ament index lookups resolve in the venv the tests run from; each
pytest-xdist worker talks on a ROS 2 domain of its own; numba's kernels are cached in one
directory that every worker and every process a test starts share."""

import os
import sys
from pathlib import Path

#: Where numba caches its compiled kernels during a test run (kept from one run to the next).
NUMBA_CACHE = Path(__file__).resolve().parents[1] / ".pytest_cache" / "numba"


def worker_domain(base, worker):
    """The ROS 2 domain of xdist worker ``worker`` ("gw0", "gw1", ...; None when serial):
    ``base`` plus the worker's number, so that workers sharing a network never see each
    other's nodes."""
    if not worker:
        return base
    return base + 1 + int(worker.removeprefix("gw"))


def pytest_configure(config):
    """Set the environment before any test builds an rclpy context or imports numba; the
    processes that tests start inherit it."""
    os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    base = int(os.environ.get("ROS_DOMAIN_ID", "0"))
    os.environ["ROS_DOMAIN_ID"] = str(worker_domain(base, os.environ.get("PYTEST_XDIST_WORKER")))
    os.environ.setdefault("NUMBA_CACHE_DIR", str(NUMBA_CACHE))
