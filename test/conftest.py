"""Shared test set-up: ament index lookups resolve in the venv the tests run from."""

import os
import sys

os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)
