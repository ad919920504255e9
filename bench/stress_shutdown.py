"""Start and stop rig + controller + recorder many times under CPU load; count the hangs.

    tools/isolated python bench/stress_shutdown.py [--cycles N] [--hogs K] [--seed S]
                                                   [--executor events|single_threaded|both]
                                                   [--stacks DIR]

Each cycle starts the three executables as a closed loop over topics (the controller's
``ztorque`` law on the rig's outputs, the recorder writing an MCAP bag), waits a random
0.3-4 s (through start-up, compiling and spinning), then sends each process SIGINT or
SIGTERM, chosen at random, in a random order with random gaps of up to 0.3 s. A process
counts as

- ``clean``: it exits 0 within 5 s of its signal;
- ``watchdog``: it exits 1 with a ``Timeout`` stack from the stop watchdog
  (``drill_sim_ros/nodes/watchdog.py``): it hung and the watchdog ended it; its stderr goes to
  ``--stacks``;
- ``startup``: the signal came during CPython's own start-up, before the entry point runs
  (docs/nodes.md): its default action ended the process at once (status -SIGINT/-SIGTERM),
  or SIGINT's KeyboardInterrupt stopped the ``site`` import (status 1, "init_import_site");
- ``alive_10s``: it is still running 10 s after its signal (the watchdog failed too); its
  Python stacks are taken with ``py-spy dump`` (when py-spy is installed: ``pip install
  py-spy``) and kept with its stderr, then it gets SIGKILL;
- ``other``: any other status or a late exit, stderr kept.

``--hogs`` busy-loop processes load the cores meanwhile. Prints one JSON object with the
host and the counts per executor. Not part of ``make bench`` or CI: hundreds of cycles take
tens of minutes.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from run_all import host  # bench/run_all.py: the script directory is on sys.path

from drill_sim_ros.nodes.start import pip_name

BIN = Path(sys.executable).parent
GRACE = 5.0  # s: the watchdog's STOP_GRACE
ALIVE = 10.0  # s after the signal: a hang the watchdog did not end


def _hog() -> None:
    while True:
        pass


def _start(name: str, executor: str, out: Path) -> subprocess.Popen:
    args = [str(BIN / pip_name(name)), "--ros-args", "-p", f"executor:={executor}"]
    if name == "rig":
        args += ["-p", "real_time_factor:=1.0"]
    elif name == "controller":
        args += ["-p", "mode:=ztorque"]
    else:
        args += ["-p", f"output:={out / 'bag'}"]
    with open(out / f"{name}.stderr", "w") as err:  # a file: a full pipe would block it
        return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=err, cwd=out)


def _verdict(proc: subprocess.Popen, signalled: float, stderr: Path) -> tuple[str, str, float]:
    try:
        proc.wait(timeout=max(0.0, signalled + ALIVE - time.monotonic()))
    except subprocess.TimeoutExpired:
        spy = shutil.which("py-spy") or shutil.which("py-spy", path=str(BIN))
        dump = (subprocess.run([spy, "dump", "--pid", str(proc.pid)], capture_output=True,
                               text=True, timeout=30) if spy else None)
        stacks = f"{dump.stdout}{dump.stderr}" if dump else "(no py-spy)\n"
        proc.kill()
        proc.wait()
        return "alive_10s", f"py-spy dump:\n{stacks}\nstderr:\n{stderr.read_text()}", ALIVE
    took = time.monotonic() - signalled
    err = stderr.read_text()
    if proc.returncode == 0 and took <= GRACE:
        return "clean", "", took
    if took <= GRACE and (proc.returncode in (-signal.SIGINT, -signal.SIGTERM) or (
            proc.returncode == 1 and "init_import_site" in err)):
        return "startup", "", took
    if proc.returncode == 1 and "Timeout" in err:
        return "watchdog", err, took
    return "other", f"status {proc.returncode} after {took:.2f} s\n{err}", took


def cycle(executor: str, rng: random.Random, stacks: Path, index: int) -> dict[str, str]:
    """One start/stop cycle; returns each executable's verdict."""
    with tempfile.TemporaryDirectory() as tmp:
        procs = {name: _start(name, executor, Path(tmp))
                 for name in ("rig", "controller", "recorder")}
        time.sleep(rng.uniform(0.3, 4.0))
        order = list(procs)
        rng.shuffle(order)
        sent = {}
        for name in order:
            sig = rng.choice((signal.SIGINT, signal.SIGTERM))
            procs[name].send_signal(sig)
            sent[name] = (sig.name, time.monotonic())
            time.sleep(rng.uniform(0.0, 0.3))
        verdicts = {}
        for name in order:
            verdict, err, _ = _verdict(procs[name], sent[name][1], Path(tmp) / f"{name}.stderr")
            verdicts[name] = verdict
            if verdict not in ("clean", "startup"):
                path = stacks / f"{executor}-{index:04d}-{name}-{sent[name][0]}-{verdict}.txt"
                path.write_text(err)
        return verdicts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=200, help="cycles per executor")
    parser.add_argument("--hogs", type=int, default=2, help="busy-loop processes")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--executor", choices=("events", "single_threaded", "both"),
                        default="both")
    parser.add_argument("--stacks", type=Path, default=Path("stress_shutdown_stacks"),
                        help="directory for the stderr of every process that did not stop cleanly")
    args = parser.parse_args()
    if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:  # a background job of a script:
        signal.signal(signal.SIGINT, signal.default_int_handler)  # children get SIGINT back
    args.stacks.mkdir(parents=True, exist_ok=True)
    executors = ("events", "single_threaded") if args.executor == "both" else (args.executor,)
    rng = random.Random(args.seed)
    hogs = [multiprocessing.Process(target=_hog, daemon=True) for _ in range(args.hogs)]
    for hog in hogs:
        hog.start()
    counts = {e: {"cycles": 0, "clean": 0, "startup": 0, "watchdog": 0, "alive_10s": 0,
                  "other": 0}
              for e in executors}
    start = time.monotonic()
    try:
        for i in range(args.cycles):
            for e in executors:
                for verdict in cycle(e, rng, args.stacks, i).values():
                    counts[e][verdict] += 1
                counts[e]["cycles"] += 1
            print(f"cycle {i + 1}/{args.cycles}: {json.dumps(counts)}", file=sys.stderr,
                  flush=True)
    finally:
        for hog in hogs:
            hog.terminate()
    print(json.dumps({"benchmark": "stress_shutdown", "host": host(),
                      "seconds": round(time.monotonic() - start, 1), "hogs": args.hogs,
                      "seed": args.seed, "processes_per_cycle": 3, "counts": counts,
                      "stacks": _shown(args.stacks)}, indent=2))


def _shown(path: Path | None) -> str | None:
    """The stacks directory as given when relative, else its name (no machine paths)."""
    if path is None:
        return None
    return path.name if path.is_absolute() else str(path)


if __name__ == "__main__":
    main()
