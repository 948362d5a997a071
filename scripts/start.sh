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
  --duration S      sim time to run [s] (default: the scenario's duration)
  --controller C    wbc (default) or hold (joint-space hold, no balance)
  --no-flywheel     flywheel pitch control off in flight (paper Fig. 12 comparison)
  --free-running    step on the wall clock, as a robot runs (newest command held for
                    gate.hold_time; late and missing commands reported as deadlines)
  --gui             open the PyBullet GUI (needs a display)
  --namespace NS    run every node in namespace NS (topics become NS/joint_states, ...)
  --domain-id N     ROS_DOMAIN_ID for this run (default: $ROS_DOMAIN_ID or 0)
  --no-record       do not record the run (default: a bag in bags/<date-time>/)
  -h, --help        this text

Environment: ROS_AUTOMATIC_DISCOVERY_RANGE defaults to LOCALHOST (DDS stays on this
machine). Logs of each node go to out/<date-time>/. Every topic is recorded to the bag
bags/<date-time>/ (scripts/bag info|plot BAG, scripts/replay BAG).
USAGE
}

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
duration="" ; free=false ; gui=false ; ns="" ; controller=wbc ; flywheel=true
record=true  # --no-record
while [ $# -gt 0 ]; do
  case "$1" in
    --duration) duration="${2:?--duration needs a value}"; shift 2 ;;
    --free-running) free=true; shift ;;
    --controller) controller="${2:?--controller needs wbc or hold}"; shift 2 ;;
    --no-flywheel) flywheel=false; shift ;;
    --gui) gui=true; shift ;;
    --namespace) ns="${2:?--namespace needs a value}"; shift 2 ;;
    --domain-id) export ROS_DOMAIN_ID="${2:?--domain-id needs a value}"; shift 2 ;;
    --no-record) record=false; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "start.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

# shellcheck source=bootstrap.sh
source "$root/scripts/bootstrap.sh"

run_dir="$root/out/$(date +%Y%m%d-%H%M%S)"
mkdir -p "$run_dir"
common=(--ros-args)
if [ -n "$ns" ]; then
  [ "${ns#/}" = "$ns" ] && ns="/$ns"  # ROS wants an absolute namespace
  common+=(-r "__ns:=$ns")
fi
if [ -z "$duration" ]; then  # the scenario's duration (config/scenario.yaml)
  duration="$(python -c 'from wheelleg_control.in_process_loop import load_scenario; print(load_scenario().duration)')"
fi
sim_args=("${common[@]}" --params-file "$root/config/sim.yaml" -p "duration:=$duration")
$free && sim_args+=(-p lockstep:=false)
$gui && sim_args+=(-p gui:=true)
sim_time=(-p use_sim_time:=true)
# The controller and the scenario player need no ROS clock (the controller answers each
# state with that state's stamp; the player reads /clock itself): without use_sim_time
# they have no second /clock subscription (each costs the simulator ~30 us a /clock).
case "$controller" in
  wbc) ctl_module=wheelleg_control.controller_node
       ctl_args=("${common[@]}" --params-file "$root/config/controller.yaml")
       $flywheel || ctl_args+=(-p controller.flight.flywheel:=false) ;;
  hold) ctl_module=wheelleg_control.joint_hold_node
        ctl_args=("${common[@]}" --params-file "$root/config/joint_hold.yaml" "${sim_time[@]}") ;;
  *) echo "start.sh: --controller must be wbc or hold, not '$controller'" >&2; exit 2 ;;
esac
planner_args=("${common[@]}" --params-file "$root/config/planner.yaml" "${sim_time[@]}")
scenario_args=("${common[@]}" --params-file "$root/config/scenario.yaml")

# --- stopping: SIGINT to every node, SIGKILL after 5 s; no node outlives this script ---
pids=() ; names=() ; sim_pid=""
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
stopping=false
cleanup() {  # on exit, Ctrl-C, kill, or a closed terminal / dropped ssh session
  $stopping && return 0
  stopping=true
  stop_all
  sleep 0.2  # the tee of the simulator's log
  grep -h "deadline summary" "$run_dir/simulator.log" 2>/dev/null \
    | sed 's/^.*\]: /[start] simulator /' || true
  if [ -n "${rec_pid:-}" ]; then  # recorder (wheelleg_bag): last, after every other node
    stop_one "$rec_pid" recorder
    grep "closed " "$run_dir/recorder.log" | sed 's/^.*\]: /[start] recorder: /' || true
    echo "[start] bag: $bag_dir"
    rec_pid=""
  fi
}
rec_pid="" ; bag_dir=""
trap 'cleanup' EXIT
trap 'echo "[start] interrupted: stopping the nodes" >&2; cleanup; exit 130' INT TERM
trap 'cleanup; exit 129' HUP
# Nodes off the control loop (recorder, planner, scenario player) run at a lower CPU
# priority (nice 19, the lowest), so that on a busy machine the simulator and the controller get a
# core when a control period needs one (the recorder has 2 s of queue per topic; the
# planner speaks only when a command comes).
background=(nice -n 19)
start_node() {  # name log module args...: start a node off the control loop
  local name="$1" log="$2"; shift 2
  "${background[@]}" python -m "$@" >"$log" 2>&1 &
  pids+=($!) ; names+=("$name")
}

# --- recorder (wheelleg_bag): started first, stopped last so that the bag is complete ---
bag_dir="$root/bags/$(basename "$run_dir")"
start_recorder() {
  "${background[@]}" python -m wheelleg_bag.recorder_node "${common[@]}" --params-file "$root/config/recorder.yaml" \
    -p "output:=$bag_dir" >"$run_dir/recorder.log" 2>&1 &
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
start_node planner "$run_dir/planner.log" wheelleg_planner.planner_node "${planner_args[@]}"
python -m wheelleg_sim.sim_node "${sim_args[@]}" > >(tee "$run_dir/simulator.log") 2>&1 &
sim_pid=$!
pids+=($sim_pid) ; names+=(simulator)
start_node "scenario player" "$run_dir/scenario.log" wheelleg_planner.scenario_node "${scenario_args[@]}"
# Sim time starts with the controller's first command. Before that the scenario player
# must reach the planner and see /clock, or its first commands would be lost.
for _ in $(seq 300); do
  grep -q "ready: planner matched" "$run_dir/scenario.log" && break
  kill -0 "$sim_pid" 2>/dev/null || break
  sleep 0.1
done
python -m "$ctl_module" "${ctl_args[@]}" >"$run_dir/controller.log" 2>&1 &  # in the loop
pids+=($!) ; names+=(controller)

status=0
wait "$sim_pid" || status=$?
cleanup  # every node, then the recorder; prints the simulator's deadline summary
if [ "$status" -ne 0 ]; then
  echo "[start] simulator exited with status $status; see $run_dir" >&2
  exit "$status"
fi
echo "[start] done; logs in $run_dir"
if $record && [ "$controller" = wbc ]; then
  python -m wheelleg_bag.metrics_report "$bag_dir" --json "$run_dir/metrics.json" || status=$?
  exit "$status"
fi
