"""The engine (wheelleg_eval.engine, Dask distributed): every case's result comes back
under its key from a local cluster as from this process; a worker killed under a case
costs only a retry on another worker (a study run against a scheduler and two worker
processes started as separate hosts would be); a case that kills every worker it runs
on comes back as a LostCase that says so, and the other cases still finish."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import cloudpickle
import pytest

from wheelleg_eval.engine import RETRIES, CaseEngine, EngineError, LostCase
from wheelleg_eval.sweep.results_table import read_table

REPO = Path(__file__).resolve().parents[2]
DASK = Path(sys.executable).with_name("dask")

cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers cannot import tests


def square(x: int) -> int:
    return x * x


def dies_on_three(x: int) -> int:
    if x == 3:
        os._exit(1)  # the worker process dies under the case
    return x


def test_a_local_cluster_gives_every_result_under_its_key_as_in_process():
    cases = [(f"c{i}", i) for i in range(6)]
    streamed = []
    with CaseEngine(workers=2) as engine:
        pooled = engine.run(square, cases, lambda key, result: streamed.append(key))
    with CaseEngine(workers=0) as engine:
        here = engine.run(square, cases)
    assert pooled == here == {f"c{i}": i * i for i in range(6)}
    assert sorted(streamed) == sorted(pooled)


def test_keys_must_be_unique():
    with CaseEngine(workers=0) as engine, pytest.raises(ValueError, match="unique"):
        engine.run(square, [("a", 1), ("a", 2)])


@pytest.mark.slow
def test_a_case_that_kills_its_workers_is_lost_and_reported_the_others_finish():
    """The local cluster's nannies restart a dead worker; the case is tried RETRIES + 1
    times, then reported, and does not hold the others."""
    with CaseEngine(workers=2) as engine:
        results = engine.run(dies_on_three, [(i, i) for i in range(5)])
    assert {k: v for k, v in results.items() if k != 3} == {0: 0, 1: 1, 2: 2, 4: 4}
    assert isinstance(results[3], LostCase)
    assert f"died {RETRIES + 1} times" in results[3].reason, results[3].reason


def _start(*args: str, log: Path) -> subprocess.Popen:
    return subprocess.Popen([str(DASK), *args], stdout=log.open("w"), stderr=subprocess.STDOUT,
                            cwd=REPO, start_new_session=True)


@pytest.mark.slow
def test_a_study_survives_a_worker_killed_under_a_case(tmp_path):
    """A scheduler and two worker processes (no nanny: a dead worker stays dead, as a
    host that went down) on the loopback; scripts/sweep runs a 4-case study against the
    scheduler's address; one worker is SIGKILLed while it runs a case. Every case has
    its row, none lost, and the killed worker's case ran on the other."""
    if not DASK.exists():
        pytest.skip(f"no dask CLI beside {sys.executable}")
    address_file = tmp_path / "scheduler.json"
    processes = [_start("scheduler", "--host", "127.0.0.1", "--port", "0",
                        "--no-dashboard", "--scheduler-file", str(address_file),
                        log=tmp_path / "scheduler.log")]
    try:
        deadline = time.monotonic() + 60
        while not address_file.exists():
            assert time.monotonic() < deadline, (tmp_path / "scheduler.log").read_text()
            time.sleep(0.1)  # polling for the scheduler's address file
        for i in range(2):
            processes.append(_start("worker", "--scheduler-file", str(address_file),
                                    "--nthreads", "1", "--no-nanny", "--no-dashboard",
                                    "--host", "127.0.0.1", log=tmp_path / f"worker{i}.log"))
        from distributed import Client

        client = Client(scheduler_file=str(address_file), timeout=30)
        try:
            client.wait_for_workers(2, timeout=60)
            study = tmp_path / "study.yaml"
            study.write_text("scenario: jump\nparameters:\n  jump.speed: [0.0, 0.5]\n"
                             "  jump.wheel_clearance: [0.3, 0.35]\n")
            address = client.scheduler.address
            sweep = subprocess.Popen(
                [sys.executable, "-m", "wheelleg_eval.sweep.cli", str(study), "--out",
                 str(tmp_path / "out"), "--scheduler", address], cwd=REPO,
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            killed = None
            deadline = time.monotonic() + 120
            while killed is None and sweep.poll() is None:
                assert time.monotonic() < deadline, "no case started"
                busy = [w for w, keys in client.processing().items() if keys]
                if busy:
                    pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
                    time.sleep(0.5)  # well into the case (a case takes > 1 s)
                    os.kill(pid, signal.SIGKILL)
                    killed = pid
                else:
                    time.sleep(0.05)  # polling for a worker busy with a case
            out, _ = sweep.communicate(timeout=300)
        finally:
            client.close()
        assert killed is not None, out
        assert sweep.returncode == 0, out
        rows = read_table(tmp_path / "out" / "results.csv")
        assert len(rows) == 4 and {r["status"] for r in rows} == {"pass"}, out
        assert not any(str(r["error"]).startswith("lost") for r in rows), rows
        assert "4 cases: 4 pass" in out, out
    finally:
        for process in processes:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=30)


def test_a_scheduler_that_does_not_answer_is_a_clear_error():
    with pytest.raises(EngineError, match="cannot reach the Dask scheduler tcp://127.0.0.1:9"):
        with CaseEngine("tcp://127.0.0.1:9", connect_timeout=1.0):
            pass
