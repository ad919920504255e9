"""docs/sensors.md's telemetry table is what ``tools/telemetry_table.py`` computes (offline
closed loops on the vertical preset, about half a minute)."""

import subprocess
import sys
from pathlib import Path

import pytest

TOOL = Path(__file__).resolve().parents[2] / "tools" / "telemetry_table.py"


@pytest.mark.slow
def test_the_telemetry_table_is_current():
    run = subprocess.run([sys.executable, str(TOOL), "--check"], capture_output=True,
                         text=True, timeout=280)
    assert run.returncode == 0, run.stdout + run.stderr
