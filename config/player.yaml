# Player node (wheelleg_bag/wheelleg_bag/ros/player_node.py): replays a bag. Every key is
# required (wheelleg_bag.playback.PlayerConfig; `ros2 param describe /player NAME` says
# what each is, its unit and range); scripts/replay BAG sets `bag`.
/**:
  ros__parameters:
    # Bag folder (or .mcap file) to play [path].
    bag: ""
    # Playback speed factor [-]: 1 = the recorded timing, 2 = twice as fast.
    rate: 1.0
    # Space-separated topics to play; "" = all (with resim: cmd_vel jump_command).
    # Relative names match in any namespace ("cmd_vel" plays /robot1/cmd_vel too).
    topics: ""
    # Play again and again until stopped.
    loop: false
    # Publish /clock from the bag's time at this rate [Hz]; 0 = off (the recorded /clock,
    # if any, is then played as is). When on, the recorded /clock is not played.
    clock: 0.0
    # Keep-last depth of each publisher [messages] (reliable subscribers that lag get
    # this much slack).
    qos_depth: 1000
    # Wait until every publisher has this many subscribers before playing (0 = at once).
    wait_for_subscribers: 0
    # Re-simulate: send only the command topics, each when the live /clock reaches the sim
    # time it was recorded at (the /clock last received before it in the bag).
    resim: false
    # The robot to play in a bag of several robots (robots in namespaces /robot1, ...):
    # "robot2" plays /robot2/* and the global /clock, /tf, /tf_static, and relative
    # `topics` are robot2's. "" = the bag's only robot (a bag of several is refused,
    # naming them, unless every name in `topics` is absolute). scripts/replay --ns sets it.
    namespace: ""
