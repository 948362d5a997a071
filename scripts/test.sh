#!/usr/bin/env bash
# Run the wheelleg test suite (bootstraps the venv on first use).
# Usage: scripts/test.sh [pytest args]   e.g. scripts/test.sh -k planner -x
#
# 1. the layers contract (import-linter, .importlinter): what may import what;
# 2. the tests, in parallel (pytest-xdist, WHEELLEG_TEST_WORKERS processes, default 4: most
#    DDS tests wait on discovery and messages, so 4 share the 2 cores of the reference
#    machine), except those marked `realtime` (closed-loop runs that several tests need
#    are played once per session: wheelleg_eval/test/shared_runs.py);
# 3. the `realtime` tests (they measure wall-clock deadlines: free-running freshness),
#    one at a time on the otherwise idle machine.
# Every test has a time limit (pytest.ini: timeout). Quick runs: scripts/test.sh -m "not slow".
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=bootstrap.sh
source "$root/scripts/bootstrap.sh"
cd "$root"
echo "[test] the layers contract (lint-imports)"
lint-imports --no-cache >/dev/null || { lint-imports --no-cache; exit 1; }
workers="${WHEELLEG_TEST_WORKERS:-4}"
# numpy's OpenBLAS: one thread per process (the matrices are small; its spinning threads
# would only compete with the other workers for the 2 cores)
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
status=0
python -m pytest -n "$workers" --dist worksteal -m "not realtime" "$@" || status=$?
realtime=0
python -m pytest -m realtime "$@" || realtime=$?
[ "$realtime" -eq 5 ] && realtime=0  # no realtime test selected
[ "$status" -eq 5 ] && status=0
if [ "$status" -ne 0 ]; then exit "$status"; fi
exit "$realtime"
