#!/usr/bin/env bash
# Bootstrap the project's Python environment from nothing, idempotently:
#   1. a venv on Python 3.11 (pybullet 3.2.7 has Linux wheels only up to cp311),
#   2. the pinned dependencies of requirements.txt (ROS 2 Jazzy from PyPI wheels,
#      PyBullet, Pinocchio, ProxSuite, mcap, rosbags, pytest, ...),
#   3. wheelleg_msgs built with cmake against the venv (the venv is the ament prefix),
#   4. tf2_msgs (interfaces/tf2_msgs_for_pypi_wheels: the wheels have none) built the same
#      way, unless `import tf2_msgs.msg` already works from elsewhere (a ROS install),
#   5. the wheelleg Python packages put on the venv's path (wheelleg.pth).
# Each step is skipped when its inputs have not changed (hash stamps in $VENV/.wheelleg).
# Two bootstraps at once (two shells, start.sh and a test run) take turns (flock).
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
  # sha256 of the files' contents, in order; patterns (quoted) are expanded in $root,
  # one that matches nothing adds nothing
  _wl_hash() { (cd "$root" && shopt -s nullglob && cat $@ | sha256sum | cut -d' ' -f1); }

  # 1. venv on Python 3.11
  if [ ! -x "$venv/bin/python" ]; then
    command -v "$py" >/dev/null 2>&1 || {
      _wl_fail "step 1/5: '$py' not found" \
        "install Python 3.11 or set WHEELLEG_PYTHON to a Python 3.11 interpreter"; return 1; }
    "$py" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' || {
      _wl_fail "step 1/5: '$py' is not Python 3.11" \
        "pybullet 3.2.7 ships Linux wheels only up to cp311: set WHEELLEG_PYTHON to a 3.11 interpreter"; return 1; }
    echo "[bootstrap] 1/5 creating venv $venv"
    "$py" -m venv "$venv" || { _wl_fail "step 1/5: python -m venv $venv" "check disk space and that python3.11-venv is installed"; return 1; }
  fi
  mkdir -p "$logs"

  # Steps 2-5 under a lock on the venv: a second bootstrap waits, then finds the stamps.
  local lock_fd="" status=0
  if command -v flock >/dev/null 2>&1 && exec {lock_fd}>"$stamps/lock"; then
    flock -w 900 "$lock_fd" || {
      exec {lock_fd}>&-
      _wl_fail "another bootstrap has held $stamps/lock for 15 min" \
        "look for a hung 'cmake' or 'pip' (ps -ef), end it, then run the command again"; return 1; }
  fi
  _wl_bootstrap_steps || status=$?
  [ -n "$lock_fd" ] && exec {lock_fd}>&-
  return $status
}

# Steps 2-5 (bash's dynamic scope: root, venv, stamps, logs of _wl_bootstrap).
_wl_bootstrap_steps() {
  # 2. pinned dependencies
  local req_hash
  req_hash="$(_wl_hash requirements.txt)"
  if [ "$(cat "$stamps/requirements.sha" 2>/dev/null)" != "$req_hash" ]; then
    echo "[bootstrap] 2/5 installing pinned dependencies (requirements.txt, ~1 min)"
    "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$root/requirements.txt" \
      >"$logs/pip.log" 2>&1 || {
      _wl_fail "step 2/5: pip install -r requirements.txt" \
        "check access to PyPI (pip config list), then run the command again" "$logs/pip.log"; return 1; }
    echo "$req_hash" >"$stamps/requirements.sha"
  fi

  # 3. wheelleg_msgs (rosidl, cmake) into the venv
  local msgs_hash
  msgs_hash="$(_wl_hash wheelleg_msgs/CMakeLists.txt wheelleg_msgs/package.xml 'wheelleg_msgs/msg/*.msg' \
    'wheelleg_msgs/srv/*.srv' 'wheelleg_msgs/action/*.action' \
    scripts/bootstrap/drop_foreign_include_dirs.cmake requirements.txt)"
  if [ "$(cat "$stamps/msgs.sha" 2>/dev/null)" != "$msgs_hash" ] \
    || ! "$venv/bin/python" -c 'import wheelleg_msgs.msg' >/dev/null 2>&1; then
    _wl_build_interfaces "3/5" wheelleg_msgs "$root/wheelleg_msgs" msgs "~20 s" || return 1
    echo "$msgs_hash" >"$stamps/msgs.sha"
  fi

  # 4. tf2_msgs into the venv, only where nothing else provides it: the Jazzy wheels have
  #    no tf2_msgs; a sourced ROS install (or a wheel, one day) has the real one.
  local tf2_src="interfaces/tf2_msgs_for_pypi_wheels" tf2_hash tf2_from
  tf2_hash="$(_wl_hash "$tf2_src/CMakeLists.txt" "$tf2_src/package.xml" "$tf2_src/msg/*.msg" \
    "$tf2_src/srv/*.srv" "$tf2_src/action/*.action" \
    scripts/bootstrap/drop_foreign_include_dirs.cmake requirements.txt)"
  if [ "$(cat "$stamps/tf2_msgs.sha" 2>/dev/null)" != "$tf2_hash" ] \
    || ! "$venv/bin/python" -c 'import tf2_msgs.msg' >/dev/null 2>&1; then
    # Built here before (the stamp, the module in the venv): rebuilt when changed; a
    # tf2_msgs that imports from elsewhere (PYTHONPATH of a ROS install, a wheel) is used.
    tf2_from="$("$venv/bin/python" -c 'import tf2_msgs.msg as m; print(m.__file__)' 2>/dev/null)"
    if [ -n "$tf2_from" ] && { [ ! -f "$stamps/tf2_msgs.sha" ] || [ "${tf2_from#"$venv"/}" = "$tf2_from" ]; }; then
      :  # another source provides tf2_msgs: nothing to build
    else
      _wl_build_interfaces "4/5" tf2_msgs "$root/$tf2_src" tf2_msgs "~15 s" || return 1
      echo "$tf2_hash" >"$stamps/tf2_msgs.sha"
    fi
  fi

  # 5. the wheelleg Python packages, from the source tree (a .pth file: edits take
  #    effect at once; colcon users build the same packages with their setup.py)
  local pth site
  site="$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
  pth="$site/wheelleg.pth"
  printf '%s\n' "$root/wheelleg_common" "$root/wheelleg_description" "$root/wheelleg_ros" \
    "$root/wheelleg_sim" "$root/wheelleg_planner" "$root/wheelleg_control" "$root/wheelleg_bag" \
    "$root/wheelleg_navigation" "$root/wheelleg_perception" "$root/wheelleg_eval" "$root/wheelleg_bringup" "$root/wheelleg_testing" >"$pth.new" && mv "$pth.new" "$pth" || {
    _wl_fail "step 5/5: writing $pth" "check that the venv is writable"; return 1; }

  export WHEELLEG_ROOT="$root" WHEELLEG_VENV="$venv"
  export PATH="$venv/bin:$PATH"
  # Keep DDS traffic on this machine unless the user says otherwise (Jazzy's default
  # SUBNET range sends multicast out of the machine).
  export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
  return 0
}

# Build one rosidl interface package with cmake into the venv (the venv is the ament
# prefix) and check that its Python module imports. Args: step, package, source dir,
# log name, duration hint.
_wl_build_interfaces() {
  local step="$1" pkg="$2" src="$3" log="$logs/$4.log" took="$5" build tool
  for tool in cmake make cc c++; do
    command -v "$tool" >/dev/null 2>&1 || {
      _wl_fail "step $step: '$tool' not found (needed to build $pkg)" \
        "install it, e.g. apt-get install cmake make g++"; return 1; }
  done
  echo "[bootstrap] $step building $pkg ($took)"
  build="$stamps/build/$pkg"
  rm -rf "$build" && mkdir -p "$build"
  (
    cd "$build" || exit 1
    export PATH="$venv/bin:$PATH" AMENT_PREFIX_PATH="$venv" CMAKE_PREFIX_PATH="$venv"
    cmake "$src" -DCMAKE_INSTALL_PREFIX="$venv" -DBUILD_TESTING=OFF \
      -DPython3_EXECUTABLE="$venv/bin/python" \
      -DCMAKE_PROJECT_INCLUDE="$root/scripts/bootstrap/drop_foreign_include_dirs.cmake" &&
      make -j"$(nproc)" && make install
  ) >"$log" 2>&1 || {
    _wl_fail "step $step: building $pkg" \
      "read $log; a changed interface file must still parse (rosidl)" "$log"; return 1; }
  "$venv/bin/python" -c "import $pkg.msg" >>"$log" 2>&1 || {
    _wl_fail "step $step: $pkg built but does not import" "read $log" "$log"; return 1; }
}

if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  set -u
  _wl_bootstrap || exit 1
  echo "[bootstrap] ready: $WHEELLEG_VENV (source scripts/bootstrap.sh to activate)"
else
  _wl_bootstrap
fi
