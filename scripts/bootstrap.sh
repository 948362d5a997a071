#!/usr/bin/env bash
# Bootstrap the project's Python environment from nothing, idempotently:
#   1. a venv on Python 3.11 (pybullet 3.2.7 has Linux wheels only up to cp311),
#   2. the pinned dependencies of requirements.txt (ROS 2 Jazzy from PyPI wheels,
#      PyBullet, Pinocchio, ProxSuite, mcap, rosbags, pytest, ...),
#   3. wheelleg_msgs built with cmake against the venv (the venv is the ament prefix),
#   4. the wheelleg Python packages put on the venv's path (wheelleg.pth).
# Each step is skipped when its inputs have not changed (hash stamps in $VENV/.wheelleg).
#
# Usage: scripts/bootstrap.sh            (prints where the venv is)
#        source scripts/bootstrap.sh     (also activates it in the calling shell)
# Environment: WHEELLEG_VENV (default <repo>/.venv), WHEELLEG_PYTHON (default python3.11).

_wl_bootstrap() {
  local root venv py stamps logs
  root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  venv="${WHEELLEG_VENV:-$root/.venv}"
  py="${WHEELLEG_PYTHON:-python3.11}"
  stamps="$venv/.wheelleg"
  logs="$stamps/logs"

  _wl_fail() {  # step, what to do, log file
    echo "[bootstrap] FAILED: $1" >&2
    echo "[bootstrap] what to do: $2" >&2
    if [ -n "${3:-}" ] && [ -f "$3" ]; then
      echo "[bootstrap] last lines of $3:" >&2
      tail -n 25 "$3" >&2
    fi
    return 1
  }
  _wl_hash() { (cd "$root" && cat "$@" | sha256sum | cut -d' ' -f1); }

  # 1. venv on Python 3.11
  if [ ! -x "$venv/bin/python" ]; then
    command -v "$py" >/dev/null 2>&1 || {
      _wl_fail "step 1/4: '$py' not found" \
        "install Python 3.11 or set WHEELLEG_PYTHON to a Python 3.11 interpreter"; return 1; }
    "$py" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' || {
      _wl_fail "step 1/4: '$py' is not Python 3.11" \
        "pybullet 3.2.7 ships Linux wheels only up to cp311: set WHEELLEG_PYTHON to a 3.11 interpreter"; return 1; }
    echo "[bootstrap] 1/4 creating venv $venv"
    "$py" -m venv "$venv" || { _wl_fail "step 1/4: python -m venv $venv" "check disk space and that python3.11-venv is installed"; return 1; }
  fi
  mkdir -p "$logs"

  # 2. pinned dependencies
  local req_hash
  req_hash="$(_wl_hash requirements.txt)"
  if [ "$(cat "$stamps/requirements.sha" 2>/dev/null)" != "$req_hash" ]; then
    echo "[bootstrap] 2/4 installing pinned dependencies (requirements.txt, ~1 min)"
    "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$root/requirements.txt" \
      >"$logs/pip.log" 2>&1 || {
      _wl_fail "step 2/4: pip install -r requirements.txt" \
        "check access to PyPI (pip config list), then run the command again" "$logs/pip.log"; return 1; }
    echo "$req_hash" >"$stamps/requirements.sha"
  fi

  # 3. wheelleg_msgs (rosidl, cmake) into the venv
  local msgs_hash build
  msgs_hash="$(_wl_hash wheelleg_msgs/CMakeLists.txt wheelleg_msgs/package.xml wheelleg_msgs/msg/*.msg \
    scripts/bootstrap/drop_foreign_include_dirs.cmake requirements.txt)"
  if [ "$(cat "$stamps/msgs.sha" 2>/dev/null)" != "$msgs_hash" ] \
    || ! "$venv/bin/python" -c 'import wheelleg_msgs.msg' >/dev/null 2>&1; then
    for tool in cmake make cc c++; do
      command -v "$tool" >/dev/null 2>&1 || {
        _wl_fail "step 3/4: '$tool' not found (needed to build wheelleg_msgs)" \
          "install it, e.g. apt-get install cmake make g++"; return 1; }
    done
    echo "[bootstrap] 3/4 building wheelleg_msgs (~20 s)"
    build="$stamps/build/wheelleg_msgs"
    rm -rf "$build" && mkdir -p "$build"
    (
      cd "$build" || exit 1
      export PATH="$venv/bin:$PATH" AMENT_PREFIX_PATH="$venv" CMAKE_PREFIX_PATH="$venv"
      cmake "$root/wheelleg_msgs" -DCMAKE_INSTALL_PREFIX="$venv" -DBUILD_TESTING=OFF \
        -DPython3_EXECUTABLE="$venv/bin/python" \
        -DCMAKE_PROJECT_INCLUDE="$root/scripts/bootstrap/drop_foreign_include_dirs.cmake" &&
        make -j"$(nproc)" && make install
    ) >"$logs/msgs.log" 2>&1 || {
      _wl_fail "step 3/4: building wheelleg_msgs" \
        "read $logs/msgs.log; a changed .msg file must still parse (rosidl)" "$logs/msgs.log"; return 1; }
    "$venv/bin/python" -c 'import wheelleg_msgs.msg' >>"$logs/msgs.log" 2>&1 || {
      _wl_fail "step 3/4: wheelleg_msgs built but does not import" "read $logs/msgs.log" "$logs/msgs.log"; return 1; }
    echo "$msgs_hash" >"$stamps/msgs.sha"
  fi

  # 4. the wheelleg Python packages, from the source tree (a .pth file: edits take
  #    effect at once; colcon users build the same packages with their setup.py)
  local pth site
  site="$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
  pth="$site/wheelleg.pth"
  printf '%s\n' "$root/wheelleg_common" "$root/wheelleg_sim" "$root/wheelleg_planner" \
    "$root/wheelleg_control" "$root/wheelleg_bag" >"$pth.new" && mv "$pth.new" "$pth" || {
    _wl_fail "step 4/4: writing $pth" "check that the venv is writable"; return 1; }

  export WHEELLEG_ROOT="$root" WHEELLEG_VENV="$venv"
  export PATH="$venv/bin:$PATH"
  # Keep DDS traffic on this machine unless the user says otherwise (Jazzy's default
  # SUBNET range sends multicast out of the machine).
  export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
  return 0
}

if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  set -u
  _wl_bootstrap || exit 1
  echo "[bootstrap] ready: $WHEELLEG_VENV (source scripts/bootstrap.sh to activate)"
else
  _wl_bootstrap
fi
