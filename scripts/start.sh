#!/usr/bin/env bash
# Start the wheelleg node graph headless on the default scenario.
set -euo pipefail

usage() {
  cat <<'USAGE'
Usage: scripts/start.sh [options]

Starts the wheelleg node graph headless on the default scenario (config/scenario.yaml:
the paper's §4.1 run, 0 -> 2 m/s in 3 s, 0.45 m jumps at 3.35 s and 5.85 s, 9 s):
simulator, planner, whole-body controller and the scenario player, in lockstep over
DDS, recorded to a bag; stops when the scenario's sim time is over and prints the
metrics table (from the bag). Bootstraps the project venv on first use.

Options:
  --duration S      sim time to run [s] (default: the scenario's duration; with --idle
                    0 = until stopped, Ctrl-C)
  --urdf FILE       the robot to simulate and control (default: wheelleg_description's
                    wheelleg.urdf); the planner and the controller derive their
                    robot-dependent values from it (check it first: scripts/robot_check FILE)
  --idle            no scenario: the robot stands and waits for commands (cmd_vel,
                    jump_command, the jump action; see "Talking to the graph")
  --scenario NAME   paper (default: config/scenario.yaml, played by the scenario player)
                    or path: the path follower (wheelleg_navigation) drives twice around a
                    10 m square with rounded corners on the robot's odometry and jumps a
                    box on the first side each lap (config/path_follower.yaml)
  --controller C    wbc (default) or hold (joint-space hold, no balance)
  --no-flywheel     flywheel pitch control off in flight (paper Fig. 12 comparison)
  --free-running    step on the wall clock, as a robot runs (newest command held for
                    gate.hold_time; late and missing commands reported as deadlines)
  --compose         the simulator and the controller in one process, on one executor
                    (wheelleg_container: the same nodes, names, parameters and topics;
                    measured faster, see docs/architecture.md); the default for one robot
  --separate        every node in a process of its own (always with --robots N)
  --real-time-factor X
                    sim s per wall s (lockstep: paced at X, 0 = as fast as possible;
                    free-running: X > 0). Default: 0 for a scenario run in lockstep,
                    1.0 for --idle (a person or another node drives the robot) and
                    free-running
  --gui             open the PyBullet GUI (needs a display)
  --namespace NS    run every node in namespace NS (topics become NS/joint_states, ...)
  --robots N        N robots side by side in one world (one simulator, one /clock):
                    robot k in namespace /robotk (topics /robot1/joint_states, ...,
                    frames robot1/odom, ...) with its own planner, controller and
                    scenario player; one bag records all (scripts/bag ... --ns robot2)
  --domain-id N     ROS_DOMAIN_ID for this run (default: $ROS_DOMAIN_ID or 0)
  --no-record       do not record the run (default: a bag in bags/<date-time>/)
  -h, --help        this text

Environment: ROS_AUTOMATIC_DISCOVERY_RANGE defaults to LOCALHOST (DDS stays on this
machine). Logs of each node go to out/<date-time>/ ($WHEELLEG_RUNS_DIR instead of out/).
Every topic is recorded to the bag bags/<date-time>/ ($WHEELLEG_BAGS_DIR instead of
bags/; scripts/bag info|plot BAG, scripts/replay BAG); the recorder's
closing line and the metrics say what the recording misses ("recording gaps: ...").

A node that dies is named at once ("[start] ERROR: the planner (pid N) died ...").
The recorder's or the controller's death stops the run (exit status 1; a bag the
recorder could not close is recovered); the planner's or the scenario player's is
reported and the run goes on (the controller stops the robot), and start.sh exits 1.
Every node ends with start.sh, however it ends (kill -9 included: each node watches
its parent). A domain where a simulator already runs (a node publishes /clock) is
refused before anything starts: two simulators would fight over /clock. Exit status: 0 done (1 if the metrics say the robot fell), 1 a node died,
2 bad options, the simulator's status if it failed, 129/130 on HUP/INT/TERM.
USAGE
}

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
duration="" ; free=false ; gui=false ; ns="" ; controller=wbc ; flywheel=true
record=true  # --no-record
robots=""  # --robots N
idle=false  # --idle
scenario=paper  # --scenario NAME
urdf=""  # --urdf FILE
rtf=""  # --real-time-factor X
compose=true  # --separate: false (one robot: the simulator and the controller in one process)
while [ $# -gt 0 ]; do
  case "$1" in
    --duration) duration="${2:?--duration needs a value}"; shift 2 ;;
    --free-running) free=true; shift ;;
    --real-time-factor) rtf="${2:?--real-time-factor needs a value}"; shift 2 ;;
    --separate) compose=false; shift ;;
    --compose) compose=true; shift ;;
    --controller) controller="${2:?--controller needs wbc or hold}"; shift 2 ;;
    --no-flywheel) flywheel=false; shift ;;
    --gui) gui=true; shift ;;
    --namespace) ns="${2:?--namespace needs a value}"; shift 2 ;;
    --robots) robots="${2:?--robots needs a number}"; shift 2 ;;
    --idle) idle=true; shift ;;
    --scenario) scenario="${2:?--scenario needs paper or path}"; shift 2 ;;
    --urdf) urdf="${2:?--urdf needs a file}"; shift 2 ;;
    --domain-id) export ROS_DOMAIN_ID="${2:?--domain-id needs a value}"; shift 2 ;;
    --no-record) record=false; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "start.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

case "$scenario" in
  paper) ;;
  path) if $idle || [ -n "$robots" ]; then
          echo "start.sh: --scenario path drives one robot: not with --idle or --robots" >&2; exit 2
        fi ;;
  *) echo "start.sh: --scenario must be paper or path, not '$scenario'" >&2; exit 2 ;;
esac
if [ -n "$robots" ]; then
  case "$robots" in
    ''|*[!0-9]*) echo "start.sh: --robots needs a whole number >= 1, not '$robots'" >&2; exit 2 ;;
  esac
  if [ "$robots" -lt 1 ] || [ "$robots" -gt 16 ]; then
    echo "start.sh: --robots must be 1 to 16, not $robots" >&2; exit 2
  fi
  if [ -n "$ns" ]; then
    echo "start.sh: --robots and --namespace: choose one (--robots puts robot k in /robotk)" >&2
    exit 2
  fi
fi

# Several robots: a process per node (the container holds one node of each kind).
[ -n "$robots" ] && compose=false
if [ -n "$rtf" ]; then
  if ! [[ "$rtf" =~ ^[0-9]+(\.[0-9]*)?$|^\.[0-9]+$ ]]; then
    echo "start.sh: --real-time-factor needs a number >= 0, not '$rtf'" >&2; exit 2
  fi
  [[ "$rtf" == *.* ]] || rtf="$rtf.0"  # a double parameter: 1 -> 1.0
  [[ "$rtf" == .* ]] && rtf="0$rtf"
  if $free && [[ "$rtf" =~ ^[0.]+$ ]]; then
    echo "start.sh: --free-running needs --real-time-factor > 0 (0 = as fast as possible is for lockstep)" >&2
    exit 2
  fi
elif $idle || $free; then rtf=1.0  # someone drives the robot on the wall clock
else rtf=0.0  # a scenario in lockstep: as fast as possible
fi

if [ -n "$urdf" ]; then
  [ -f "$urdf" ] || { echo "start.sh: --urdf: no such file: $urdf" >&2; exit 2; }
  urdf="$(cd "$(dirname "$urdf")" && pwd)/$(basename "$urdf")"
fi

# shellcheck source=bootstrap.sh
source "$root/scripts/bootstrap.sh"

# One simulator per domain: another graph's /clock would drive this one's nodes.
if ! probe="$(python -m wheelleg_ros.domain_probe 2>&1)"; then
  echo "[start] ERROR: $probe" >&2
  exit 2
fi

# out/<date-time>/ (logs) and bags/<date-time>/ (the bag), "-2", "-3", ... added when
# another run started in the same second.
runs_root="${WHEELLEG_RUNS_DIR:-$root/out}" ; bags_root="${WHEELLEG_BAGS_DIR:-$root/bags}"
mkdir -p "$runs_root" "$bags_root"
run_name="$(date +%Y%m%d-%H%M%S)" ; n=1
while [ -e "$bags_root/$run_name" ] || ! mkdir "$runs_root/$run_name" 2>/dev/null; do
  n=$((n + 1)) ; run_name="$(date +%Y%m%d-%H%M%S)-$n"
done
run_dir="$runs_root/$run_name"
common=(--ros-args)
if [ -n "$ns" ]; then
  [ "${ns#/}" = "$ns" ] && ns="/$ns"  # ROS wants an absolute namespace
  common+=(-r "__ns:=$ns")
fi
# The robots: one in $ns (default), or /robot1 ... /robotN in one world (--robots N).
robot_ns=("$ns") ; sim_robots=()
if [ -n "$robots" ]; then
  robot_ns=()
  for k in $(seq "$robots"); do robot_ns+=("/robot$k"); sim_robots+=("robot$k"); done
fi
several() { [ ${#sim_robots[@]} -gt 0 ]; }
list_param() {  # name items...: a ROS string-array parameter override, name:=['a','b']
  local name="$1" out="" item; shift
  for item in "$@"; do out+="${out:+,}'$item'"; done
  echo "$name:=[$out]"
}
robot_dir() {  # namespace: where that robot's node logs go
  if several; then mkdir -p "$run_dir${1}"; echo "$run_dir${1}"; else echo "$run_dir"; fi
}
robot_name() {  # namespace node: "the planner" or "the /robot2 planner"
  if several; then echo "$1 $2"; else echo "$2"; fi
}
if [ -z "$duration" ] && $idle; then duration=0; fi  # idle: until stopped
if [ -z "$duration" ] && [ "$scenario" = path ]; then  # config/path_follower.yaml
  duration="$(python -c 'from wheelleg_eval.path_run import path_follower_config; print(path_follower_config().duration)')"
fi
if [ -z "$duration" ]; then  # the scenario's duration (config/scenario.yaml)
  duration="$(python -c 'from wheelleg_eval.in_process_loop import load_scenario; print(load_scenario().duration)')"
fi
# Every node gets the shared settings (config/robot.yaml) first, then its own file.
shared=(--params-file "$root/config/robot.yaml")
sim_args=("${common[@]}" "${shared[@]}" --params-file "$root/config/sim.yaml" -p "duration:=$duration" -p "real_time_factor:=$rtf")
several && sim_args+=(-p "$(list_param robot_namespaces "${sim_robots[@]}")")
[ -n "$urdf" ] && sim_args+=(-p "urdf:=$urdf")
$free && sim_args+=(-p lockstep:=false)
# The path scenario's world: its box (config/path_follower.yaml, the simulator's section).
[ "$scenario" = path ] && sim_args+=(--params-file "$root/config/path_follower.yaml")
# Lockstep: sim time starts once the lockstep peers this script starts have reported.
if $idle; then sim_args+=(-p lockstep_peers:=planner)
elif [ "$scenario" = path ]; then sim_args+=(-p lockstep_peers:=planner,path_follower)
else sim_args+=(-p lockstep_peers:=planner,scenario); fi
$gui && sim_args+=(-p gui:=true)
sim_time=(-p use_sim_time:=true)
# The controller and the scenario player need no ROS clock (the controller answers each
# state with that state's stamp; the player reads /clock itself): without use_sim_time
# they have no second /clock subscription (each costs the simulator ~30 us a /clock).
case "$controller" in
  wbc) ctl_module=wheelleg_control.ros.controller_node
       ctl_args=("${shared[@]}" --params-file "$root/config/controller.yaml")
       $flywheel || ctl_args+=(-p controller.flight.flywheel:=false) ;;
  hold) ctl_module=wheelleg_control.ros.joint_hold_node
        ctl_args=("${shared[@]}" --params-file "$root/config/joint_hold.yaml" "${sim_time[@]}") ;;
  *) echo "start.sh: --controller must be wbc or hold, not '$controller'" >&2; exit 2 ;;
esac
planner_args=("${shared[@]}" --params-file "$root/config/planner.yaml" "${sim_time[@]}")
# The commander: the scenario player, or the path follower (--scenario path).
if [ "$scenario" = path ]; then
  commander=(wheelleg_navigation.ros.path_follower_node) ; commander_name="path follower"
  commander_log=path_follower.log
  scenario_args=("${shared[@]}" --params-file "$root/config/path_follower.yaml")
else
  commander=(wheelleg_planner.ros.scenario_node) ; commander_name="scenario player"
  commander_log=scenario.log
  scenario_args=("${shared[@]}" --params-file "$root/config/scenario.yaml")
fi
ros_args() {  # namespace: the start of a robot's node's --ros-args
  if several; then echo "--ros-args -r __ns:=$1"; else echo "${common[*]}"; fi
}

# --- stopping: SIGINT to every node, SIGKILL after 5 s; no node outlives this script ---
# Each node also watches this script (wheelleg_ros.node_runner.watch_parent: SIGTERM
# from the kernel when it ends, SIGKILL included; WHEELLEG_PARENT_PID if it ended before).
export WHEELLEG_PARENT_PID=$$
pids=() ; names=() ; sim_pid="" ; sim_held=false ; guard_pid=""
stop_one() {  # pid name: SIGINT, then SIGKILL after 5 s, saying so
  local pid="$1" name="$2"
  kill -0 "$pid" 2>/dev/null || { wait "$pid" 2>/dev/null || true; return 0; }
  kill -INT "$pid" 2>/dev/null || true
  for _ in $(seq 50); do
    kill -0 "$pid" 2>/dev/null || { wait "$pid" 2>/dev/null || true; return 0; }
    sleep 0.1
  done
  echo "[start] the $name (pid $pid) ignored SIGINT for 5 s: killed (SIGKILL)" >&2
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
}
stop_all() {  # the simulator first (its deadline totals stay clean), then the rest in parallel
  local i waiters=()
  [ -n "${sim_pid:-}" ] && stop_one "$sim_pid" simulator
  for i in "${!pids[@]}"; do
    stop_one "${pids[$i]}" "${names[$i]}" &
    waiters+=($!)
  done
  for i in "${waiters[@]}"; do wait "$i" 2>/dev/null || true; done
  pids=() ; names=()
}
# The simulator held (SIGSTOP) while the controller joins: see "the controller's first
# commands in the bag" below.
hold_sim() {
  kill -STOP "$sim_pid" 2>/dev/null || return 0
  sim_held=true
  ( while kill -0 $$ 2>/dev/null; do sleep 0.2; done; kill -CONT "$sim_pid" 2>/dev/null ) &
  guard_pid=$!
}
release_sim() {
  $sim_held || return 0
  kill -CONT "$sim_pid" 2>/dev/null || true
  sim_held=false
  kill "$guard_pid" 2>/dev/null || true
  wait "$guard_pid" 2>/dev/null || true
}
# --- progress line: on a terminal only ([ -t 1 ]; never in a log file or a pipe) ---
# One updating line (sim time / duration, achieved RTF, phase, speed) from the first
# robot's wbc/status (wheelleg_bringup.run_progress: best effort, depth 1, nice 19).
progress_pid=""
progress_start() {
  [ -t 1 ] && [ "$controller" = wbc ] || return 0
  # shellcheck disable=SC2046  # ros_args: words on purpose
  hup_ignored nice -n 19 python -m wheelleg_bringup.run_progress --duration "$duration" \
    $(ros_args "${robot_ns[0]}") 2>"$run_dir/progress.log" &
  progress_pid=$!
}
progress_stop() {  # SIGINT: the line is erased as it ends
  [ -n "${progress_pid:-}" ] || return 0
  kill -INT "$progress_pid" 2>/dev/null || true
  wait "$progress_pid" 2>/dev/null || true
  progress_pid=""
}
# --- end progress line ---
stopping=false
cleanup() {  # on exit, Ctrl-C, kill, or a closed terminal / dropped ssh session
  $stopping && return 0
  stopping=true
  progress_stop  # the progress line is erased before any closing output
  release_sim  # a stopped process takes no SIGINT
  stop_all
  sleep 0.2  # the tee of the simulator's log
  grep -h "deadline summary" "$run_dir/simulator.log" 2>/dev/null \
    | sed -e 's/^.*\]: \(\/[^:]*\): /[start] simulator \1: /' -e 's/^.*\]: /[start] simulator /' || true
  if [ -n "${rec_pid:-}" ]; then  # recorder (wheelleg_bag): last, after every other node
    stop_one "$rec_pid" recorder
    rec_pid=""
  fi
  if [ -n "${bag_dir:-}" ] && [ -d "$bag_dir" ]; then
    grep "closed " "$run_dir/recorder.log" | sed -e 's/^.*\]: /[start] recorder: /' \
      -e 's/; recording gaps: /\n[start] recording gaps: /' || true
    if [ ! -f "$bag_dir/metadata.yaml" ]; then  # the recorder died without closing it
      echo "[start] the bag was not closed: recovering it (scripts/bag recover)" >&2
      python -m wheelleg_eval.bag_cli recover "$bag_dir" | sed 's/^/[start] /' || true
    fi
    echo "[start] bag: $bag_dir"
  fi
}
describe_exit() {  # exit status -> "exit status N" or "killed by SIGX"
  if [ "$1" -gt 128 ] && [ "$1" -lt 160 ]; then echo "killed by SIG$(kill -l $(($1 - 128)))"
  else echo "exit status $1"; fi
}
report_death() {  # name pid status log: the line that names a node that died, its last lines
  echo "[start] ERROR: the $1 (pid $2) died ($(describe_exit "$3")); last lines of $4:" >&2
  tail -n 5 "$4" 2>/dev/null | sed 's/^/[start]   /' >&2 || true
}
rec_pid="" ; bag_dir=""
trap 'cleanup' EXIT
trap 'echo "[start] interrupted: stopping the nodes" >&2; cleanup; exit 130' INT TERM
trap 'echo "[start] hangup (SIGHUP): stopping the nodes" >&2 || true; cleanup; exit 129' HUP
# Priorities. In lockstep every node runs at normal priority: the planner and the
# scenario player are lockstep peers (the simulator runs at most peer_lag ahead of
# them), and at nice 19 on a busy machine they starved and held the whole run back;
# the recorder at nice 19 starved too (its DDS threads for 0.2 s at a time: the
# simulator's writers overwrote ticks it never got). Free-running, deadlines come
# first: the nodes off the control loop (planner, scenario player, recorder) run at
# nice 19 (the lowest), so that the simulator and the controller get a core when a
# period needs one (the recorder has its subscriptions' depth of slack; what it loses
# is counted and reported).
if $free; then background=(nice -n 19); else background=(); fi
if $free; then rec_priority=(nice -n 19); else rec_priority=(); fi
# A node is started (in the background: "hup_ignored ... &") with SIGHUP ignored: a closed
# terminal or a dropped ssh session reaches this script, which stops the nodes in order
# (the recorder last, its bag complete), and not each node at once. (A node run by
# hand ends cleanly on SIGHUP; ignored at its start, it stays ignored: nohup's rule.)
hup_ignored() { trap '' HUP; exec "$@"; }
logs=()
start_node() {  # name log module args...: start a node off the control loop
  local name="$1" log="$2"; shift 2
  hup_ignored "${background[@]}" python -m "$@" >"$log" 2>&1 &
  pids+=($!) ; names+=("$name") ; logs+=("$log")
}

# --- recorder (wheelleg_bag): started first, stopped last so that the bag is complete ---
bag_dir="$bags_root/$run_name"
start_recorder() {
  local extra=()
  several && extra+=(-p "$(list_param namespaces "${robot_ns[@]}")")
  hup_ignored "${rec_priority[@]}" python -m wheelleg_bag.ros.recorder_node "${common[@]}" "${shared[@]}" --params-file "$root/config/recorder.yaml" \
    -p "output:=$bag_dir" "${extra[@]}" >"$run_dir/recorder.log" 2>&1 &
  rec_pid=$!
  for _ in $(seq 300); do  # until it says it is subscribed and writing (<= 30 s)
    grep -q "ready: recording" "$run_dir/recorder.log" && return 0
    kill -0 "$rec_pid" 2>/dev/null || break
    sleep 0.1
  done
  echo "[start] the recorder did not start; see $run_dir/recorder.log:" >&2
  tail -n 5 "$run_dir/recorder.log" >&2
  return 1
}
if $record; then start_recorder; fi
# --- end recorder ---

echo "[start] logs: $run_dir (ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-0}, discovery ${ROS_AUTOMATIC_DISCOVERY_RANGE})"
progress_start  # the progress line (a terminal only): drawn from the first wbc/status on
for r in "${robot_ns[@]}"; do
  # shellcheck disable=SC2046  # ros_args: words on purpose
  start_node "$(robot_name "$r" planner)" "$(robot_dir "$r")/planner.log" \
    wheelleg_planner.ros.planner_node $(ros_args "$r") "${planner_args[@]}"
done
start_simulator() {  # the simulator's process (with --compose: and the controller's)
  if $compose; then
    local kind=controller
    [ "$controller" = hold ] && kind=joint_hold
    # shellcheck disable=SC2046
    hup_ignored python -m wheelleg_bringup.container --node sim "${sim_args[@]}" \
      --node "$kind" $(ros_args "${robot_ns[0]}") "${ctl_args[@]}" \
      > >(hup_ignored tee "$run_dir/simulator.log") 2>&1 &
  else
    hup_ignored python -m wheelleg_sim.ros.sim_node "${sim_args[@]}" > >(hup_ignored tee "$run_dir/simulator.log") 2>&1 &
  fi
  sim_pid=$!
  pids+=($sim_pid) ; logs+=("$run_dir/simulator.log")
  if $compose; then names+=("simulator and controller (one process)"); else names+=(simulator); fi
}
$compose || start_simulator
$idle || for r in "${robot_ns[@]}"; do
  # shellcheck disable=SC2046
  start_node "$(robot_name "$r" "$commander_name")" "$(robot_dir "$r")/$commander_log" \
    "${commander[@]}" $(ros_args "$r") "${scenario_args[@]}"
done
# --compose: the controller answers the start state at once; sim time starts once the
# planner and the scenario player (lockstep peers, in the graph by now) have reported.
$compose && start_simulator
# Sim time starts with the controllers' first commands. Before that each scenario player
# must reach its planner and see /clock, or its first commands would be lost.
$idle || $compose || for r in "${robot_ns[@]}"; do
  for _ in $(seq 300); do
    grep -q "ready: planner matched" "$(robot_dir "$r")/$commander_log" && break
    kill -0 "$sim_pid" 2>/dev/null || break
    sleep 0.1
  done
done

# --- the controller's first commands in the bag ---
# The controller answers the simulator's start state as soon as it has matched the
# simulator, and that first command starts sim time. Its publishers are volatile: what
# they send before the recorder has matched them never reaches the bag (on a busy
# machine the recorder, at nice 19, matched a new node up to 0.6 s late: the first
# 20-300 joint_commands were missing). So the simulator is held (SIGSTOP: it sends no
# state, and no robot_description, to the new controller) until the recorder says it
# has matched the controller's publishers; a guard resumes it should this script die
# meanwhile (a stopped process would not take the SIGTERM of its parent watch).
recorded() {  # topic (full name): the recorder has subscribed to it
  grep -qF "subscribed to $1 " "$run_dir/recorder.log" 2>/dev/null
}
matched_by_recorder() {  # topic (full name): the recorder has matched a publisher of it
  grep -qE ": $1: [1-9][0-9]* publisher\(s\) matched" "$run_dir/recorder.log"
}
gate=()
if $record && ! $compose; then  # composed: sim time waits for the peers' first reports
  for r in "${robot_ns[@]}"; do
    for topic in joint_commands wbc/status; do
      [ "$controller" = hold ] && [ "$topic" = wbc/status ] && continue
      recorded "$r/$topic" && gate+=("$r/$topic")
    done
  done
fi
[ ${#gate[@]} -gt 0 ] && hold_sim
ctl_pids=()
$compose || for r in "${robot_ns[@]}"; do
  log="$(robot_dir "$r")/controller.log"
  # shellcheck disable=SC2046
  hup_ignored python -m "$ctl_module" $(ros_args "$r") "${ctl_args[@]}" \
    $(several && [ "$controller" = wbc ] && echo "-p frame_prefix:=${r#/}/") >"$log" 2>&1 &  # in the loop
  ctl_pids+=($!)
  pids+=($!) ; names+=("$(robot_name "$r" controller)") ; logs+=("$log")
done
controllers_alive() {
  local p; for p in "${ctl_pids[@]}"; do kill -0 "$p" 2>/dev/null || return 1; done
}
if $sim_held; then
  waited=0
  while [ "$waited" -lt 300 ]; do  # <= 30 s
    ready=true
    for topic in "${gate[@]}"; do matched_by_recorder "$topic" || ready=false; done
    $ready && break
    controllers_alive || break
    { [ -n "$rec_pid" ] && kill -0 "$rec_pid" 2>/dev/null; } || break
    sleep 0.1; waited=$((waited + 1))
  done
  if ! $ready && controllers_alive && kill -0 "$rec_pid" 2>/dev/null; then
    echo "[start] WARNING: the recorder has not matched the controller's ${gate[*]} after" \
      "$((waited / 10)) s: its first commands may be missing from the bag" >&2
  fi
  release_sim
fi

if $idle; then  # say when the robots stand and take commands (sim time runs)
  for _ in $(seq 300); do
    [ "$(grep -c " claims " "$run_dir/simulator.log" 2>/dev/null)" -ge ${#robot_ns[@]} ] && break
    kill -0 "$sim_pid" 2>/dev/null || break
    sleep 0.1
  done
  echo "[start] ready: standing and waiting for commands on ${robot_ns[*]:-/}" \
    "(cmd_vel, jump_command, the jump action); Ctrl-C stops"
fi

# --- the run: until the simulator ends; a node that dies is named at once ---
status=0 ; died=() ; fatal=""
watch_run() {
  local i s
  while :; do
    if ! kill -0 "$sim_pid" 2>/dev/null; then wait "$sim_pid" || status=$?; return 0; fi
    if [ -n "$rec_pid" ] && ! kill -0 "$rec_pid" 2>/dev/null; then
      s=0; wait "$rec_pid" || s=$?
      echo "[start] ERROR: the recorder (pid $rec_pid) ended ($(describe_exit "$s")) before" \
        "the run did: the rest of the run would not be recorded; stopping the run" >&2
      tail -n 5 "$run_dir/recorder.log" | sed 's/^/[start]   /' >&2 || true
      rec_pid=""
      died+=(recorder) ; fatal=recorder ; return 0
    fi
    for i in "${!pids[@]}"; do
      [ "${pids[$i]}" = "$sim_pid" ] && continue
      kill -0 "${pids[$i]}" 2>/dev/null && continue
      s=0; wait "${pids[$i]}" || s=$?
      local name="${names[$i]}" pid="${pids[$i]}" log="${logs[$i]}"
      unset 'pids[i]' 'names[i]' 'logs[i]'
      [ "${name%"$commander_name"}" != "$name" ] && [ "$s" -eq 0 ] && continue  # its scenario is over
      report_death "$name" "$pid" "$s" "$log"
      died+=("$name")
      if [ "${name%controller}" != "$name" ]; then
        echo "[start] ERROR: no controller: stopping the run" >&2
        fatal=controller ; return 0
      fi
      echo "[start] the run goes on without the $name (the controller stops the robot)" >&2
    done
    sleep 0.2
  done
}
watch_run
cleanup  # every node, then the recorder; prints the simulator's deadline summary
if [ -n "$fatal" ]; then
  echo "[start] ERROR: the run was stopped: the $fatal died; logs in $run_dir" >&2
  exit 1
fi
if [ "$status" -ne 0 ]; then
  echo "[start] simulator exited with status $status; see $run_dir" >&2
  exit "$status"
fi
echo "[start] done; logs in $run_dir"
if [ ${#died[@]} -gt 0 ]; then
  status=1
  echo "[start] ERROR: died during the run: ${died[*]}; logs in $run_dir" >&2
fi
if $record && [ "$controller" = wbc ]; then
  scored=0
  python -m wheelleg_eval.metrics_report "$bag_dir" --json "$run_dir/metrics.json" || scored=$?
  [ "$status" -eq 0 ] && status=$scored
fi
exit "$status"
