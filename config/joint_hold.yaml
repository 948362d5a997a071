# Joint-hold bring-up controller (wheelleg_control/joint_hold.py); the node is
# wheelleg_control/ros/joint_hold_node.py.
/**:
  ros__parameters:
    # Hip/knee stiffness [N m/rad]: 400 N m/rad keeps the 51 kg robot's crouch within
    # ~0.5 rad under its weight (knee load ~80 N m at the 0.85 m stance).
    kp: 400.0
    # Hip/knee damping [N m s/rad]: ~critical for a thigh+torso inertia of a few kg m^2.
    kd: 20.0
    # Wheel damping [N m s/rad]: the wheels are otherwise free (no balance control).
    wheel_kd: 1.0
