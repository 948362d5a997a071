"""The paper's scenario (config/scenario.yaml, Xin et al. 2023 §4.1) on the whole graph:
simulator, planner, controller, scenario player and (``record:=true``) the recorder.

    ros2 launch wheelleg_bringup paper_scenario.launch.py
    ros2 launch wheelleg_bringup paper_scenario.launch.py namespace:=robot1 duration:=5.0 \
        record:=true bag:=bags/my_run

Arguments: ``namespace`` (of every node, "" = none), ``use_sim_time`` (the planner's,
true; the controller and the scenario player work from stamps and /clock without it, as
in scripts/start.sh), ``duration`` (sim time [s] after which the simulator ends the run;
default the scenario's), ``real_time_factor`` (the simulator's pace, sim s per wall s;
0 = as fast as possible, the default of a scenario run), ``record`` (true) and ``bag`` (the recorder's output folder,
strftime codes allowed; default config/recorder.yaml's, relative to the working
directory). Parameters: the project's files (config/*.yaml, installed in
share/wheelleg_common/config), with only these arguments on top.

Order, as scripts/start.sh: the recorder first; the planner, the simulator (lockstep: it
waits for the first command) and the scenario player once the recorder says "ready:
recording"; the controller (whose first command starts sim time) once the scenario
player says "ready: planner matched", so that the first commands reach the planner in
time. All at normal priority (the planner and the scenario player are lockstep peers:
the simulator waits for them when they lag). The launch ends when the simulator reaches ``duration`` (or the controller or the recorder
ends): every node gets SIGINT and the recorder closes its bag.

What this launch file does NOT do, and scripts/start.sh does (use start.sh for
reproducible, recorded runs and the paper's figures):
- hold the simulator (SIGSTOP) until the recorder has matched the controller's
  joint_commands and wbc/status: here the bag may miss the first commands;
- stop the nodes in order (the simulator first, the recorder last) with a 5 s SIGKILL
  deadline naming the node, and watch its nodes through WHEELLEG_PARENT_PID (launch
  sends SIGINT to all at once, then SIGTERM after its own timeout);
- give each run unique out/ and bags/ folders with the logs, repeat the simulator's
  deadline summary, and print the metrics table (run `ros2 run wheelleg_bag
  metrics_report BAG` yourself);
- the --controller hold, --no-flywheel, --free-running and --gui options (pass
  parameters with your own launch file or `ros2 run ... --ros-args -p`).
"""

from __future__ import annotations

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from wheelleg_bringup.project import (after_log_line, is_true, params_file, project_value,
                                      shared_params_file,
                                      scenario_duration)



def _graph(context, *_args, **_kwargs):
    """The nodes, from the launch arguments' values."""
    namespace = LaunchConfiguration("namespace").perform(context)
    use_sim_time = is_true(LaunchConfiguration("use_sim_time").perform(context))
    duration = float(LaunchConfiguration("duration").perform(context))
    rtf = float(LaunchConfiguration("real_time_factor").perform(context))
    record = is_true(LaunchConfiguration("record").perform(context))
    bag = LaunchConfiguration("bag").perform(context)

    simulator = Node(
        package="wheelleg_sim", executable="sim_node", name="simulator",
        namespace=namespace, output="screen",
        parameters=[shared_params_file(), params_file("simulator"),
                    {"duration": duration, "real_time_factor": rtf,
                     "lockstep_peers": "planner,scenario"}])
    planner = Node(
        package="wheelleg_planner", executable="planner_node", name="planner",
        namespace=namespace, output="screen",
        parameters=[shared_params_file(), params_file("planner"), {"use_sim_time": use_sim_time}])
    scenario = Node(
        package="wheelleg_planner", executable="scenario_node", name="scenario",
        namespace=namespace, output="screen",
        parameters=[shared_params_file(), params_file("scenario")])
    controller = Node(
        package="wheelleg_control", executable="controller_node", name="controller",
        namespace=namespace, output="screen",
        parameters=[shared_params_file(), params_file("controller")])
    recorder = Node(
        package="wheelleg_bag", executable="recorder_node", name="recorder",
        namespace=namespace, output="screen",
        parameters=[shared_params_file(), params_file("recorder"), {"output": bag}])

    def end_with(process, why: str):
        return RegisterEventHandler(OnProcessExit(
            target_action=process, on_exit=[EmitEvent(event=Shutdown(reason=why))]))

    rest = [
        planner, simulator, scenario,
        end_with(simulator, "the simulator ended (duration reached)"),
        after_log_line(scenario, "ready: planner matched",
                       [controller, end_with(controller, "the controller ended")]),
    ]
    if not record:
        return rest
    return [recorder, end_with(recorder, "the recorder ended"),
            after_log_line(recorder, "ready: recording", rest)]


def generate_launch_description() -> LaunchDescription:
    """Arguments (defaults from config/), then the graph."""
    return LaunchDescription([
        DeclareLaunchArgument("namespace", default_value="",
                              description="namespace of every node ('' = none)"),
        DeclareLaunchArgument("use_sim_time", default_value="true",
                              description="the planner follows the simulator's /clock"),
        DeclareLaunchArgument("duration", default_value=str(scenario_duration()),
                              description="sim time [s] after which the run ends "
                                          "(config/scenario.yaml's scenario.duration)"),
        DeclareLaunchArgument("real_time_factor", default_value="0.0",
                              description="sim s per wall s (0 = as fast as possible)"),
        DeclareLaunchArgument("record", default_value="true",
                              description="record every topic to a bag (wheelleg_bag)"),
        DeclareLaunchArgument("bag", default_value=str(project_value("recorder", "output")),
                              description="the bag's folder (strftime codes allowed)"),
        OpaqueFunction(function=_graph),
    ])
