<?xml version="1.0"?>
<!--
  wheelleg: two-wheeled-legged robot after HEBI IGOR as scaled in Xin et al. 2023 (paper §1).
  Single source of geometry, masses, inertias and joint limits for the simulator and the
  controller.

  Frames (REP-103): x forward, y left, z up. base_link is the torso, its frame at the torso
  CoM. Joint origins run along -z of the parent link, so with every joint angle zero the
  legs hang fully extended straight down and the top of the torso stands
  R + L2 + L1 + h = 0.15 + 0.5 + 0.5 + 0.2 = 1.35 m above the ground.

  Sign convention: every joint turns about +y (pitch). A positive angle turns the child's
  -z axis towards -x. The knee points FORWARD (+x) when bent: knee angle >= 0, and in a
  stance with the wheel under the hip the hip angle is negative (hip = -knee/2 for
  L1 = L2). A positive wheel angle (rate) rolls the robot forward (+x).

  From the paper: torso box 0.20 x 0.30 x 0.20 m (L x w x h), 40 kg, CoM at its centre;
  hips at (0, +-w/2, -h/2) from the torso CoM; L1 = L2 = 0.5 m; R = 0.15 m.
  Not in the paper, our plausible choice: thigh 2.0 kg, shank 1.5 kg, wheel 2.0 kg.

  Limits are our choice (not in the paper): an actuator class that the planned 0.45 m
  jumps need (DESIGN §3: takeoff ~200-250 N m at the knee, ~350 N m in the touchdown
  buffer): hip 250 N m, knee 400 N m, wheel 60 N m; hip/knee 20 rad/s, wheel 60 rad/s.
  Position limits: knee 0 (straight) .. 2.8 rad (deep crouch, 2.6 rad needed);
  hip -2.0 .. 1.0 rad (the knee-forward crouch needs about -1.3 rad).
-->
<robot name="wheelleg">
  <material name="blue"><color rgba="0.2 0.3 0.8 1"/></material>
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="black"><color rgba="0.1 0.1 0.1 1"/></material>

  <link name="base_link">
    <!-- 40 kg box 0.20 x 0.30 x 0.20 m: Ixx = m (w^2 + h^2) / 12 = 0.433333,
         Iyy = m (L^2 + h^2) / 12 = 0.266667, Izz = m (L^2 + w^2) / 12 = 0.433333 kg m^2. -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="40.0"/>
      <inertia ixx="0.433333" ixy="0" ixz="0" iyy="0.266667" iyz="0" izz="0.433333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.20 0.30 0.20"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.20 0.30 0.20"/></geometry>
    </collision>
  </link>

  <!-- IMU at the torso CoM, axes of base_link. A tiny inertial: PyBullet would give a link
       without one 1 kg. -->
  <joint name="imu_joint" type="fixed">
    <parent link="base_link"/>
    <child link="imu_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="imu_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/>
    </inertial>
  </link>

  <!-- ===================== left leg (y = +0.15 m) ===================== -->
  <joint name="left_hip" type="revolute">
    <parent link="base_link"/>
    <child link="left_thigh"/>
    <origin xyz="0 0.15 -0.10" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="1.0" effort="250" velocity="20"/>
  </joint>

  <link name="left_thigh">
    <!-- 2.0 kg slender rod of length L1 = 0.5 m, radius r = 0.03 m, CoM at mid-length:
         Ixx = Iyy = m L1^2 / 12 = 0.041667, Izz = m r^2 / 2 = 0.0009 kg m^2. -->
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.041667" ixy="0" ixz="0" iyy="0.041667" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.5"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.5"/></geometry>
    </collision>
  </link>

  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_shank"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.8" effort="400" velocity="20"/>
  </joint>

  <link name="left_shank">
    <!-- 1.5 kg slender rod of length L2 = 0.5 m, radius r = 0.03 m, CoM at mid-length:
         Ixx = Iyy = m L2^2 / 12 = 0.03125, Izz = m r^2 / 2 = 0.000675 kg m^2. -->
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.03125" ixy="0" ixz="0" iyy="0.03125" iyz="0" izz="0.000675"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.5"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.5"/></geometry>
    </collision>
  </link>

  <joint name="left_wheel" type="continuous">
    <parent link="left_shank"/>
    <child link="left_wheel_link"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="60" velocity="60"/>
  </joint>

  <link name="left_wheel_link">
    <!-- 2.0 kg solid disc, radius R = 0.15 m, thickness t = 0.05 m, axis along y:
         Iyy = m R^2 / 2 = 0.0225, Ixx = Izz = m R^2 / 4 + m t^2 / 12 = 0.011667 kg m^2. -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.011667" ixy="0" ixz="0" iyy="0.0225" iyz="0" izz="0.011667"/>
    </inertial>
    <visual>
      <!-- URDF cylinders run along z: roll by pi/2 to put the axis along y. -->
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.05"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <!-- A sphere of the wheel radius: one contact point straight below the axle that
           rolls smoothly in Bullet whatever the leg's roll (a cylinder's contact jumps
           between rim points). -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.15"/></geometry>
    </collision>
  </link>

  <!-- ===================== right leg (y = -0.15 m) ===================== -->
  <joint name="right_hip" type="revolute">
    <parent link="base_link"/>
    <child link="right_thigh"/>
    <origin xyz="0 -0.15 -0.10" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="1.0" effort="250" velocity="20"/>
  </joint>

  <link name="right_thigh">
    <!-- 2.0 kg slender rod of length L1 = 0.5 m, radius r = 0.03 m, CoM at mid-length:
         Ixx = Iyy = m L1^2 / 12 = 0.041667, Izz = m r^2 / 2 = 0.0009 kg m^2. -->
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.041667" ixy="0" ixz="0" iyy="0.041667" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.5"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.5"/></geometry>
    </collision>
  </link>

  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_shank"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.8" effort="400" velocity="20"/>
  </joint>

  <link name="right_shank">
    <!-- 1.5 kg slender rod of length L2 = 0.5 m, radius r = 0.03 m, CoM at mid-length:
         Ixx = Iyy = m L2^2 / 12 = 0.03125, Izz = m r^2 / 2 = 0.000675 kg m^2. -->
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.03125" ixy="0" ixz="0" iyy="0.03125" iyz="0" izz="0.000675"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.5"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.5"/></geometry>
    </collision>
  </link>

  <joint name="right_wheel" type="continuous">
    <parent link="right_shank"/>
    <child link="right_wheel_link"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="60" velocity="60"/>
  </joint>

  <link name="right_wheel_link">
    <!-- 2.0 kg solid disc, radius R = 0.15 m, thickness t = 0.05 m, axis along y:
         Iyy = m R^2 / 2 = 0.0225, Ixx = Izz = m R^2 / 4 + m t^2 / 12 = 0.011667 kg m^2. -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.011667" ixy="0" ixz="0" iyy="0.0225" iyz="0" izz="0.011667"/>
    </inertial>
    <visual>
      <!-- URDF cylinders run along z: roll by pi/2 to put the axis along y. -->
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.15" length="0.05"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <!-- A sphere of the wheel radius: one contact point straight below the axle that
           rolls smoothly in Bullet whatever the leg's roll (a cylinder's contact jumps
           between rim points). -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.15"/></geometry>
    </collision>
  </link>
</robot>
