"""How every drill_sim_ros executable starts, spins and stops.

``run_node`` gives the nodes one behaviour: a one-line ``PROG: error: ...`` and a non-zero
exit for anything that goes wrong at start-up (bad arguments, parameter files or parameter
values), exit 0 on SIGINT/SIGTERM at any moment with no traceback, and a clean-up that a
second Ctrl-C cannot interrupt. The node's ``executor`` parameter picks the executor.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import signal
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence

import rclpy
from rclpy.context import Context
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.task import Future

from ..paramspec import EXECUTOR, one_line
from .watchdog import StopWatchdog

EXIT_USAGE = 2


class _Signals:
    """SIGINT/SIGTERM are only remembered, never raised into whatever code runs then (numba's
    compiler, a callback holding a handle): rclpy's own handlers, installed by
    ``rclpy.init`` and chained to this one, shut the context down, which ends a
    SingleThreadedExecutor's spin; :func:`keep_spinning` ends the other loops. The first one
    also arms the stop watchdog (``watchdog``): a process still alive ``STOP_GRACE`` seconds
    later prints its threads' stacks and exits with status 1."""

    received = False
    watchdog: StopWatchdog | None = None

    @classmethod
    def take_over(cls) -> None:
        cls.received = False
        signal.signal(signal.SIGINT, cls._note)
        signal.signal(signal.SIGTERM, cls._note)
        cls.watchdog = StopWatchdog()

    @classmethod
    def release(cls) -> None:
        """Cancel the watchdog (``run_node`` is returning)."""
        if cls.watchdog is not None:
            cls.watchdog.close()
            cls.watchdog = None

    @classmethod
    def _note(cls, signum: int, frame: object) -> None:
        cls.received = True
        if cls.watchdog is not None:
            cls.watchdog.arm()


def _quiet(unraisable: object) -> None:
    """An unraisablehook for a process that is stopping anyway."""


def keep_spinning(executor: Executor) -> bool:
    """False once the executor's context is shut down or a signal came."""
    return rclpy.ok(context=executor.context) and not _Signals.received


def spin_forever(executor: Executor, until: Callable[[], bool] = lambda: False) -> None:
    """Spin until shutdown, a signal or ``until()``, in spans of 0.1 s, so that a signal is
    seen within 0.1 s whatever the executor (the EventsExecutor's ``spin`` never returns to
    Python, and a busy rig can keep rclpy's wake-up from ending a plain ``spin``). A span
    is one ``spin_until_future_complete`` on a future nobody completes: the EventsExecutor
    serves all its callbacks in C++ meanwhile, where ``spin_once`` would come back to this
    loop after each one (a fresh future per span: each call adds a done-callback to it)."""
    while keep_spinning(executor) and not until():
        executor.spin_until_future_complete(Future(), timeout_sec=0.1)


def make_executor(kind: str, context: Context | None = None,
                  warn: Callable[[str], None] | None = None) -> Executor:
    """The executor named by a node's ``executor`` parameter: ``events`` (rclpy's
    EventsExecutor: less CPU per message) or ``single_threaded``; falls
    back to the latter, with a warning, if the events executor cannot be created."""
    if kind == "events":
        try:
            from rclpy.experimental import EventsExecutor

            return EventsExecutor(context=context)
        except Exception as exc:  # an rclpy without it, or a broken build
            if warn is not None:
                warn(f"executor 'events' is not available ({one_line(exc)}); "
                     f"using single_threaded")
    return SingleThreadedExecutor(context=context)


@contextlib.contextmanager
def _c_stderr() -> Iterator[io.StringIO]:
    """Collect what C code writes to file descriptor 2 meanwhile: rcl logs "Failed to parse
    global arguments" there before it raises, and the one-line error says it better."""
    sys.stderr.flush()
    saved = os.dup(2)
    text = io.StringIO()
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield text
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            text.write(tmp.read().decode("utf-8", "replace"))


def _without_source_paths(message: str) -> str:
    """rcl's message without its ``, at /path/file.c:123`` trail."""
    return re.sub(r",? at /\S+:\d+", "", message).strip()


def error(prog: str, message: str) -> None:
    """Print ``PROG: error: message`` to stderr."""
    print(f"{prog}: error: {message}", file=sys.stderr)


def run_node(prog: str, make_node: Callable[[], Node], args: list[str] | None = None, *,
             exit_codes: Sequence[tuple[type[BaseException] | tuple[type[BaseException], ...],
                                        int]] = (),
             spin: Callable[[Executor, Node], int] | None = None,
             finish: Callable[[Node], int] | None = None) -> int:
    """Init rclpy, build the node, spin it, shut down; return the process exit code.

    ``exit_codes`` maps start-up exception types to exit codes (others: 2). ``spin`` runs
    the node and returns a code (default: spin until shutdown, 0); ``finish`` runs first in
    the clean-up and may return a non-zero code. The node's read-only ``executor``
    parameter chooses the executor (:func:`make_executor`). From the first SIGINT/SIGTERM
    the process has ``watchdog.STOP_GRACE`` seconds to get here, or the watchdog ends it.
    """
    _Signals.take_over()
    try:
        return _run(prog, make_node, args, exit_codes, spin, finish)
    finally:
        _Signals.release()


def _run(prog: str, make_node: Callable[[], Node], args: list[str] | None,
         exit_codes: Sequence[tuple[type[BaseException] | tuple[type[BaseException], ...], int]],
         spin: Callable[[Executor, Node], int] | None,
         finish: Callable[[Node], int] | None) -> int:
    """The body of :func:`run_node`, with the signals taken over."""
    try:
        with _c_stderr() as rcl_log:
            rclpy.init(args=args)
    except Exception as exc:  # rcl could not parse the arguments or a parameter file
        error(prog, _without_source_paths(one_line(exc)))
        return EXIT_USAGE
    sys.stderr.write(rcl_log.getvalue())  # what rcl said on success (warnings) is kept
    if _Signals.received:
        rclpy.try_shutdown()
        return 0
    try:
        node = make_node()
    except (KeyboardInterrupt, ExternalShutdownException):
        rclpy.try_shutdown()
        return 0
    except Exception as exc:
        stopped = _Signals.received or not rclpy.ok()  # SIGINT/SIGTERM while starting up
        rclpy.try_shutdown()
        if stopped:
            sys.unraisablehook = _quiet  # half-built rclpy objects' __del__ must not print
            return 0
        error(prog, one_line(exc))
        return next((code for kinds, code in exit_codes if isinstance(exc, kinds)), EXIT_USAGE)
    kind = (node.get_parameter("executor").value if node.has_parameter("executor")
            else EXECUTOR.default)
    try:
        if _Signals.received or not rclpy.ok():
            raise ExternalShutdownException  # stopped while starting: no executor on a dead context
        executor = make_executor(kind, warn=node.get_logger().warning)
        executor.add_node(node)
    except Exception:  # the context went away: a signal while starting up
        if rclpy.ok() and not _Signals.received:
            raise
        sys.unraisablehook = _quiet  # a half-built executor's __del__ must not print
        node.destroy_node()
        rclpy.try_shutdown()
        return 0
    code = 0
    try:
        if _Signals.received or not rclpy.ok():  # a signal since the check above: clean up
            pass
        elif spin is None:
            spin_forever(executor)
        else:
            code = spin(executor, node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if node.context.ok():
            raise
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if finish is not None:
            code = finish(node) or code
        executor.shutdown(timeout_sec=1.0)
        node.destroy_node()
        rclpy.try_shutdown()
    return code
