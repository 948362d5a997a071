"""The entry point every wheelleg node shares: --help, rclpy set-up (the project's
parameter file when none is given, :func:`init_rclpy`), configuration errors, the spin loop and a clean, quiet shutdown on SIGINT, SIGTERM, SIGHUP or the
death of the process that started the node.

Shutdown. rclpy's own signal handlers shut the context down from the signal, while a
callback may be running: a timer or subscription callback that publishes then raises
``RCLError: publisher's context is invalid`` (a traceback and exit status 1 in the
planner, controller and simulator logs). Here rclpy installs no signal handler: the
signal only sets a flag, the spin loop ends after the callback in progress, the node
waits (at most ``ACK_WAIT``) for its reliable subscribers to acknowledge what it
published (the recorder gets the run's last ticks), and the node and its timers are
destroyed before rclpy is shut down, so that no callback runs against a dead context. A second signal interrupts at once (KeyboardInterrupt). A node
with its own ``run`` loop gets KeyboardInterrupt on the first signal, unless it installs
handlers of its own (the simulator does). SIGHUP (a closed terminal or a dropped ssh
session reaches every process of the job) is turned into SIGTERM, so that it ends a
node as cleanly; unless SIGHUP was ignored when the node started (nohup's rule:
scripts/start.sh starts its nodes so, and stops them in order on its own SIGHUP).

Parent watch (:func:`watch_parent`, Linux): the kernel sends the node SIGTERM when the
process that started it ends, however it ends (``kill -9`` of scripts/start.sh
included), so that no node outlives its launcher (Linux counts the thread that
started the node: a launcher thread that ends ends its nodes). A launcher that exports
``WHEELLEG_PARENT_PID`` (start.sh does) also covers a parent that died before the
node got that far: the node then exits at once (:func:`parent_gone`).

The one module of wheelleg_common that uses rclpy (imported when a node runs).
"""

from __future__ import annotations

import ctypes
import gc
import os
import signal
import sys
from typing import Callable, TypeVar

N = TypeVar("N")

PARENT_ENV = "WHEELLEG_PARENT_PID"  # the launcher's pid, if it wants the early check
#: [s] at exit, how long a node waits for its reliable subscribers (the recorder) to
#: acknowledge what it published: its writers' histories die with it, and a recorder a
#: few hundred ms behind on a busy machine would lose the run's last ticks.
ACK_WAIT = 2.0
_PR_SET_PDEATHSIG = 1  # linux/prctl.h
_expected_parent: int | None = None


def watch_parent(signum: int = signal.SIGTERM) -> bool:
    """Ask the kernel for ``signum`` when this process's parent ends (Linux
    ``prctl(PR_SET_PDEATHSIG)``); False where that is not available. Also reads (and
    removes from the environment, so that the node's own children do not inherit it)
    ``WHEELLEG_PARENT_PID`` for :func:`parent_gone`."""
    global _expected_parent
    value = os.environ.pop(PARENT_ENV, "")
    if value.isdigit():
        _expected_parent = int(value)
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signum), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def parent_gone() -> bool:
    """True if the launcher that exported ``WHEELLEG_PARENT_PID`` is no longer this
    process's parent (it ended before :func:`watch_parent` was in place)."""
    return _expected_parent is not None and os.getppid() != _expected_parent


def run_node(make_node: Callable[[], N], name: str, description: str,
             args: list[str] | None = None,
             run: Callable[[N, object], None] | None = None,
             done: Callable[[N], bool] | None = None) -> int:
    """Run the node that ``make_node`` builds until shutdown (or ``done(node)``).

    ``run(node, executor)`` replaces the default spin loop. Exit codes: 0 on a clean
    stop, 2 on a configuration error (the message names the parameter), 1 if the
    process that started the node had already ended."""
    from rclpy.utilities import remove_ros_args

    argv = sys.argv if args is None else ["node", *args]
    if any(a in ("-h", "--help") for a in remove_ros_args(argv)[1:]):
        print(f"usage: {name} [--ros-args --params-file FILE -p NAME:=VALUE ...]\n")
        print(description.strip())
        return 0
    stop = _install_signal_handlers(interrupt_first=run is not None)
    watch_parent()
    if parent_gone():
        print(f"{name}: the process that started it has ended: not starting", file=sys.stderr)
        return 1

    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor
    from rclpy.signals import SignalHandlerOptions

    try:
        init_rclpy(name, args, signal_handler_options=SignalHandlerOptions.NO)
    except ValueError as exc:  # no project parameter file to fall back on
        print(f"{name}: configuration error: {exc}", file=sys.stderr)
        return 2
    try:
        node = make_node()  # its parameters are read-only (wheelleg_ros.parameters)
    except ValueError as exc:  # ParameterError is a ValueError
        print(f"{name}: configuration error: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    except KeyboardInterrupt:  # a second signal while starting
        rclpy.try_shutdown()
        return 0
    # Everything made so far (modules, the node, models) lives as long as the process:
    # take it out of the cyclic garbage collector's reach, so that a collection scans
    # only what a callback allocates (a full collection of the start-up heap costs
    # milliseconds, a missed control period).
    gc.collect()
    gc.freeze()
    # EventsExecutor.spin() can hang and ignore signals: spin_once in a loop instead.
    executor = EventsExecutor()
    executor.add_node(node)
    try:
        if run is not None:
            if not stop:
                run(node, executor)
        else:
            while not stop and rclpy.ok() and not (done is not None and done(node)):
                executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        # No callback may run once the context is shut down: stop the executor, then
        # destroy the node (its timers, publishers, subscriptions), then shut down.
        executor.shutdown()
        _wait_for_acks(node, ACK_WAIT)
        node.destroy_node()
        rclpy.try_shutdown()
        # Free what the node holds (native solvers and models too) while the interpreter
        # still runs, not at its teardown: the start-up heap was frozen out of the cyclic
        # collector, and objects left to interpreter exit are reported as leaks by
        # nanobind (ProxSuite's QP in the controller).
        del node, executor
        gc.unfreeze()
        gc.collect()
        # From here the process only exits. Python's teardown puts SIGINT back to its
        # default, and a launcher's SIGINT arriving then (ros2 launch stops every node
        # when the simulator ends, as the scenario player ends too) would make the exit
        # a death by signal: ignore it.
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    return 0


def run_composed(labels: list[str], makers: list[Callable[[], object]],
                 args: list[str]) -> int:
    """Several nodes in one process, on one EventsExecutor in this thread (a container):
    rclpy initialised with ``args`` (ROS arguments for every node), the nodes made by
    ``makers`` in order (``labels`` name them in the log). A node with ``compose`` and
    ``run`` (the simulator's main loop) drives the executor until its run ends;
    otherwise the executor spins until a signal, or until every node that can finish
    (a ``finished`` attribute) has. Exit codes as :func:`run_node`; 1 also if an
    exception escaped a callback (the line names the container's nodes)."""
    stop = _install_signal_handlers(interrupt_first=False)
    watch_parent()
    if parent_gone():
        print("container: the process that started it has ended: not starting",
              file=sys.stderr)
        return 1

    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor
    from rclpy.logging import get_logger
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(args=["container", "--ros-args", *args] if args else ["container"],
               signal_handler_options=SignalHandlerOptions.NO)
    nodes: list = []
    try:
        for label, make in zip(labels, makers):
            nodes.append(make())
    except ValueError as exc:  # ParameterError is a ValueError
        print(f"container: {label}: configuration error: {exc}", file=sys.stderr)
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
        return 2
    gc.collect()
    gc.freeze()  # as run_node: the start-up heap out of the cyclic collector's reach
    executor = EventsExecutor()
    for node in nodes:
        executor.add_node(node)
    driver = next((n for n in nodes if hasattr(n, "compose") and hasattr(n, "run")), None)
    finite = [n for n in nodes if hasattr(n, "finished")]
    log = get_logger("container")
    log.info(f"{len(nodes)} nodes in one process, one executor: "
             + ", ".join(n.get_fully_qualified_name() for n in nodes))
    status = 0
    try:
        if driver is not None:
            driver.compose(executor)
            driver.install_signal_handlers()
            try:
                driver.run()
            finally:
                driver.finish()
        else:
            while not stop and rclpy.ok() and not (
                    finite and len(finite) == len(nodes) and all(n.finished for n in finite)):
                executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception as exc:  # noqa: BLE001 - a node's callback raised: all of us end
        log.error(f"{type(exc).__name__} in a callback: {exc}; the container ends with "
                  f"its nodes {', '.join(n.get_fully_qualified_name() for n in nodes)}")
        status = 1
    finally:
        executor.shutdown()
        for node in nodes:
            _wait_for_acks(node, ACK_WAIT / len(nodes))
        for node in reversed(nodes):
            node.destroy_node()
        rclpy.try_shutdown()
        del nodes, driver, finite, executor
        gc.unfreeze()
        gc.collect()
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    return status


def init_rclpy(name: str, args: list[str] | None = None, **init_kwargs: object) -> None:
    """``rclpy.init`` for the node ``name`` with its command line (``sys.argv`` if
    ``args`` is None, else ``args`` without a program name), where a command line with no
    ``--params-file`` gets the project's files for the node first, the shared one and its
    own (:func:`wheelleg_common.params.with_project_params`: ``-p`` values still win); the
    first log line then names them. Raises ParameterError (a ValueError) if a file is
    missing, before rclpy is initialised."""
    import rclpy
    from rclpy.logging import get_logger

    from wheelleg_common.params import SHARED_PARAMS_FILE, with_project_params

    argv, defaults = with_project_params(sys.argv if args is None else args, name,
                                         has_program=args is None)
    rclpy.init(args=argv, **init_kwargs)
    if defaults is not None:
        get_logger(name).info(
            f"parameters from {defaults.with_name(SHARED_PARAMS_FILE)} and {defaults} (the "
            "project's files: no --params-file given)")


def _wait_for_acks(node, budget: float) -> None:
    """Wait (``budget`` s in all) until every reliable subscriber has acknowledged what
    the node's publishers sent (best-effort publishers return at once)."""
    import time

    from rclpy.duration import Duration

    deadline = time.monotonic() + budget
    for publisher in list(node.publishers):
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return
        try:
            publisher.wait_for_all_acked(Duration(nanoseconds=int(remaining * 1e9)))
        except Exception:  # noqa: BLE001 - a publisher already gone, a context shut down
            pass


class _StopFlag:
    """Set by the first SIGINT/SIGTERM (true in a boolean context)."""

    def __init__(self) -> None:
        self.signum = 0

    def __bool__(self) -> bool:
        return self.signum != 0


def _install_signal_handlers(interrupt_first: bool) -> _StopFlag:
    """SIGINT/SIGTERM set the returned flag (``interrupt_first``: raise
    KeyboardInterrupt at once, for a node's own run loop); a second one raises
    KeyboardInterrupt. SIGHUP becomes SIGTERM (to whichever handler SIGTERM has then),
    unless it is ignored already."""
    stop = _StopFlag()

    def on_stop(signum: int, _frame: object) -> None:
        first = not stop
        stop.signum = stop.signum or signum
        if interrupt_first or not first:
            raise KeyboardInterrupt

    def on_hangup(_signum: int, _frame: object) -> None:
        os.kill(os.getpid(), signal.SIGTERM)

    signal.signal(signal.SIGINT, on_stop)
    signal.signal(signal.SIGTERM, on_stop)
    if signal.getsignal(signal.SIGHUP) is not signal.SIG_IGN:  # nohup's rule (start.sh)
        signal.signal(signal.SIGHUP, on_hangup)
    return stop
