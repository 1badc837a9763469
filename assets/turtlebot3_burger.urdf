<?xml version="1.0"?>
<!--
  ROBOTIS TurtleBot3 Burger as a differential-drive robot for the testbed.

  Frames follow REP 103 (x forward, y left, z up). base_link sits on the wheel axle, midway
  between the wheels (the point the planner steers), one wheel radius above the floor.

  Figures from the manufacturer's published specifications (ROBOTIS e-Manual, TurtleBot3
  "Specifications" and the turtlebot3_description URDF; Dynamixel XL430-W250-T datasheet):
    size L x W x H 138 x 178 x 192 mm; mass about 1 kg with SBC, battery and sensors
    maximum translational velocity 0.22 m/s, rotational 2.84 rad/s
    wheel radius 0.033 m, wheel width 0.018 m, wheel separation 0.160 m
    body (collision box of turtlebot3_description) 0.140 x 0.140 x 0.143 m, centred
      0.032 m behind the axle; ball caster 0.081 m behind the axle
    motors: XL430-W250-T, stall torque 1.4 N m at 11.1 V and 1.5 N m at 12 V, no-load
      speed 57 rev/min at 11.1 V and 61 rev/min (6.39 rad/s) at 12 V.
  Wheel limits: velocity 6.39 rad/s (the 12 V no-load speed: 0.211 m/s at the rim, just
  under the published 0.22 m/s), effort 1.4 N m (the stall torque on the 11.1 V battery);
  <motor> gives the torque-speed line from the 12 V datasheet: 1.5 N m at stall, zero at
  6.39 rad/s. A scenario asking more than 0.9 x 0.211 m/s is driven slower, with a warning.

  Masses [kg]: body 0.94 (solid box; base, SBC, battery and LiDAR), wheels 0.0285 each
  (solid cylinders), caster 0.005 (solid sphere r 0.006); total 1.002. Inertias are those
  of these solids about their centres of mass.

  Wheel collision shapes are 1 mm thin disks in the wheel's mid-plane (the visual tyre is
  18 mm wide), so that the ground contact lies under the joint and the effective track is
  the wheel separation.
-->
<robot name="turtlebot3_burger">
  <material name="tyre">
    <color rgba="0.05 0.05 0.05 1"/>
  </material>
  <material name="caster">
    <color rgba="0.7 0.7 0.7 1"/>
  </material>

  <link name="base_link">
    <inertial>
      <origin xyz="-0.032 0 0.047" rpy="0 0 0"/>
      <mass value="0.94"/>
      <inertia ixx="0.003137171667" ixy="0" ixz="0" iyy="0.003137171667" iyz="0" izz="0.003070666667"/>
    </inertial>
    <visual>
      <origin xyz="-0.032 0 0.047" rpy="0 0 0"/>
      <geometry>
        <box size="0.14 0.14 0.143"/>
      </geometry>
      <material name="body">
        <color rgba="0.3 0.3 0.3 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="-0.032 0 0.047" rpy="0 0 0"/>
      <geometry>
        <box size="0.14 0.14 0.143"/>
      </geometry>
    </collision>
  </link>

  <link name="left_wheel_link">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0285"/>
      <inertia ixx="8.528625e-06" ixy="0" ixz="0" iyy="1.551825e-05" iyz="0" izz="8.528625e-06"/>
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

  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel_link"/>
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="1.4" velocity="6.39"/>
    <motor stall_torque="1.5" no_load_speed="6.39"/>
  </joint>

  <link name="right_wheel_link">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0285"/>
      <inertia ixx="8.528625e-06" ixy="0" ixz="0" iyy="1.551825e-05" iyz="0" izz="8.528625e-06"/>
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
    <limit effort="1.4" velocity="6.39"/>
    <motor stall_torque="1.5" no_load_speed="6.39"/>
  </joint>

  <link name="caster_back_link">
    <contact>
      <lateral_friction value="0.01"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="7.2e-08" ixy="0" ixz="0" iyy="7.2e-08" iyz="0" izz="7.2e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.006"/>
      </geometry>
      <material name="caster"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.006"/>
      </geometry>
    </collision>
  </link>

  <joint name="caster_back_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_back_link"/>
    <origin xyz="-0.081 0 -0.027" rpy="0 0 0"/>
  </joint>

</robot>
