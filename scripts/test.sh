#!/usr/bin/env bash
# Run the wheelleg test suite (bootstraps the venv on first use).
# Usage: scripts/test.sh [pytest args]   e.g. scripts/test.sh -k planner -x
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=bootstrap.sh
source "$root/scripts/bootstrap.sh"
cd "$root"
exec python -m pytest "$@"
