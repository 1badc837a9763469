<?xml version="1.0"?>
<!--
  A small differential-drive robot about the size of a TurtleBot3 Burger.

  Frames follow REP 103 (x forward, y left, z up). base_link sits on the wheel axle, midway
  between the wheels, so its origin is the point the planner steers; with the robot on the
  ground it is one wheel radius above the floor.

  Dimensions [m]: wheel radius 0.033, wheel width 0.018, track (wheel joint spacing) 0.16,
  shell radius 0.10 (the footprint), shell height 0.09 with 0.01 ground clearance, caster
  sphere radius 0.012 at x = -0.075.

  Masses [kg] and inertias [kg m^2] about each link's centre of mass:
    shell    solid cylinder  m=0.45 r=0.10 h=0.09   Ixx=Iyy=m(3r^2+h^2)/12  Izz=m r^2/2
    battery  solid box       m=0.40 0.06x0.08x0.02  Ixx=m(b^2+c^2)/12 ...
    wheel    solid cylinder  m=0.05 r=0.033 w=0.018, axis along y:
                             Iyy=m r^2/2  Ixx=Izz=m(3r^2+w^2)/12
    caster   solid sphere    m=0.02 r=0.012         I=2 m r^2/5
  The battery sits behind the axle so that the centre of mass lies inside the support
  triangle (wheels and caster) and the robot does not pitch forward when it brakes.

  Wheel limits: velocity 30 rad/s (0.99 m/s at the rim, above the 0.8 m/s cruise speed of the
  paper's experiments), effort 0.5 N m per motor. The <motor> element (read by the testbed,
  ignored by other URDF readers) gives each motor's torque-speed line at the wheel: 0.5 N m
  at stall, falling to zero at the no-load speed of 33 rad/s.

  Wheel collision shapes are 1 mm thin disks in the wheel's mid-plane (the visual tyre is
  18 mm wide): a wide cylinder touches the ground at its rim edges, which moves the contact
  off the joint and makes the effective track differ from the joint spacing.

  <contact> holds the friction PyBullet applies to each link; the loader reads the same values.
-->
<robot name="diffbot">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.022" rpy="0 0 0"/>
      <mass value="0.45"/>
      <inertia ixx="0.00142875" ixy="0" ixz="0" iyy="0.00142875" iyz="0" izz="0.00225"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.022" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.09"/>
      </geometry>
      <material name="shell">
        <color rgba="0.2 0.3 0.8 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.022" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.09"/>
      </geometry>
    </collision>
  </link>

  <link name="battery_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00022666667" ixy="0" ixz="0" iyy="0.00013333333" iyz="0"
               izz="0.00033333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.06 0.08 0.02"/>
      </geometry>
      <material name="battery">
        <color rgba="0.1 0.1 0.1 1"/>
      </material>
    </visual>
  </link>

  <joint name="battery_joint" type="fixed">
    <parent link="base_link"/>
    <child link="battery_link"/>
    <origin xyz="-0.05 0 -0.01" rpy="0 0 0"/>
  </joint>

  <link name="left_wheel_link">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.0000149625" ixy="0" ixz="0" iyy="0.000027225" iyz="0"
               izz="0.0000149625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.018"/>
      </geometry>
      <material name="tyre">
        <color rgba="0.05 0.05 0.05 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.001"/>
      </geometry>
    </collision>
  </link>

  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel_link"/>
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.5" velocity="30.0"/>
    <motor stall_torque="0.5" no_load_speed="33.0"/>
  </joint>

  <link name="right_wheel_link">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.0000149625" ixy="0" ixz="0" iyy="0.000027225" iyz="0"
               izz="0.0000149625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.018"/>
      </geometry>
      <material name="tyre"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.001"/>
      </geometry>
    </collision>
  </link>

  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel_link"/>
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.5" velocity="30.0"/>
    <motor stall_torque="0.5" no_load_speed="33.0"/>
  </joint>

  <link name="caster_link">
    <contact>
      <lateral_friction value="0.01"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0.000001152" ixy="0" ixz="0" iyy="0.000001152" iyz="0" izz="0.000001152"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.012"/>
      </geometry>
      <material name="caster">
        <color rgba="0.7 0.7 0.7 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.012"/>
      </geometry>
    </collision>
  </link>

  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_link"/>
    <origin xyz="-0.075 0 -0.021" rpy="0 0 0"/>
  </joint>
</robot>
