"""The robustness battery: the in-process loop under turns, pushes, payloads, sensor
noise, low friction, latency, boxes and repeated jumps, judged from the simulator's
ground truth (no DDS, no rclpy).

Modules, each with one job:

- :mod:`.events`: what happens to the robot during a run (timed commands, pushes,
  payloads) and their schedule;
- :mod:`.latency`: controller proxies that delay the torques;
- :mod:`.planner_queries`: jump requests and what the planner's reference does;
- :mod:`.record`: the ground-truth record of a played case (:class:`~.record.Run`);
- :mod:`.measures`: pure functions of its time series (the fall, gaps, drifts);
- :mod:`.results`: a measured figure, a case's outcome;
- :mod:`.judges`: a run -> figures, one typed class per kind of case;
- :mod:`.verdict`: a case's status and notes from its judge's figures;
- :mod:`.case`: a case's definition and the loop config it runs with;
- :mod:`.box_setup`: placing a box case's box and choosing its speed;
- :mod:`.catalogue`: the battery's cases, the fast subset, selection by name;
- :mod:`.recorder`: the per-tick ground truth taken from the simulator;
- :mod:`.player`: plays a case in an in-process loop;
- :mod:`.runner`: runs cases, in this process or a process pool;
- :mod:`.report`: the table and the JSON of the results.
"""
