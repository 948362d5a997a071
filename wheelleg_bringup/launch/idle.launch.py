"""An idle robot: simulator, planner and controller, the robot standing and waiting for
``cmd_vel`` and ``jump_command`` (or ``ros2 run wheelleg_planner drive`` / ``jump``);
the recorder with ``record:=true``. Runs until Ctrl-C.

    ros2 launch wheelleg_bringup idle.launch.py
    ros2 launch wheelleg_bringup idle.launch.py namespace:=robot1 record:=true
    ros2 topic pub --once /cmd_vel geometry_msgs/msg/Twist "{linear: {x: 1.0}}"
    ros2 run wheelleg_planner jump 0.30

Arguments: ``namespace`` (of every node, "" = none), ``use_sim_time`` (the planner's,
true), ``record`` (false) and ``bag`` (the recorder's output folder; default
config/recorder.yaml's). Parameters: the project's files (config/*.yaml, installed in
share/wheelleg_common/config); the simulator's ``duration`` is 0 (until stopped).

Order: the recorder first (if any), the rest once it says "ready: recording"; all at
normal priority (the planner is a lockstep peer). The launch ends when the simulator, the controller or the recorder ends.
What it does NOT do, and scripts/start.sh does (use start.sh for reproducible, recorded
runs): hold the simulator until the recorder has matched the controller (the bag may
miss the first commands), stop the nodes in order with a SIGKILL deadline naming the
node, keep the logs per run, print the metrics table.
"""

from __future__ import annotations

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from wheelleg_bringup.project import (after_log_line, is_true, params_file, project_value,
                                      shared_params_file)



def _graph(context, *_args, **_kwargs):
    """The nodes, from the launch arguments' values."""
    namespace = LaunchConfiguration("namespace").perform(context)
    use_sim_time = is_true(LaunchConfiguration("use_sim_time").perform(context))
    record = is_true(LaunchConfiguration("record").perform(context))
    bag = LaunchConfiguration("bag").perform(context)

    simulator = Node(
        package="wheelleg_sim", executable="sim_node", name="simulator",
        namespace=namespace, output="screen",
        parameters=[shared_params_file(), params_file("simulator"), {"duration": 0.0, "lockstep_peers": "planner"}])
    planner = Node(
        package="wheelleg_planner", executable="planner_node", name="planner",
        namespace=namespace, output="screen",
        parameters=[shared_params_file(), params_file("planner"), {"use_sim_time": use_sim_time}])
    controller = Node(
        package="wheelleg_control", executable="controller_node", name="controller",
        namespace=namespace, output="screen",
        parameters=[shared_params_file(), params_file("controller")])

    def end_with(process, why: str):
        return RegisterEventHandler(OnProcessExit(
            target_action=process, on_exit=[EmitEvent(event=Shutdown(reason=why))]))

    rest = [planner, simulator, controller,
            end_with(simulator, "the simulator ended"),
            end_with(controller, "the controller ended")]
    if not record:
        return rest
    recorder = Node(
        package="wheelleg_bag", executable="recorder_node", name="recorder",
        namespace=namespace, output="screen",
        parameters=[shared_params_file(), params_file("recorder"), {"output": bag}])
    return [recorder, end_with(recorder, "the recorder ended"),
            after_log_line(recorder, "ready: recording", rest)]


def generate_launch_description() -> LaunchDescription:
    """Arguments (defaults from config/), then the graph."""
    return LaunchDescription([
        DeclareLaunchArgument("namespace", default_value="",
                              description="namespace of every node ('' = none)"),
        DeclareLaunchArgument("use_sim_time", default_value="true",
                              description="the planner follows the simulator's /clock"),
        DeclareLaunchArgument("record", default_value="false",
                              description="record every topic to a bag (wheelleg_bag)"),
        DeclareLaunchArgument("bag", default_value=str(project_value("recorder", "output")),
                              description="the bag's folder (strftime codes allowed)"),
        OpaqueFunction(function=_graph),
    ])
