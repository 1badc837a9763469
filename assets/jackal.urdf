<?xml version="1.0"?>
<!--
  Clearpath Robotics Jackal UGV (the robot of the BARN navigation challenge) as the 4x4
  skid-steer it is, for the testbed.

  Frames follow REP 103 (x forward, y left, z up). base_link sits on the wheel axles' plane,
  midway between the four wheels (the point the planner steers), one wheel radius above the
  floor.

  Figures from the manufacturer's published specifications (Clearpath Jackal datasheet and
  the jackal_description / jackal_control packages):
    external dimensions L x W x H 508 x 430 x 250 mm; mass 17 kg; maximum payload 20 kg
    maximum speed 2.0 m/s (jackal_control: linear max_velocity 2.0 m/s)
    ground clearance 65 mm
    wheel radius 0.098 m, track 0.37559 m, wheelbase 0.262 m, four wheels of 0.477 kg.
  The body is a box of the published external dimensions from the ground clearance up (185 mm
  high), so that, seen from above, it covers all four wheels and the bumpers.

  Each side's two wheels are driven alike, as the real Jackal's are; the testbed slides them
  on Coulomb friction (sim.core.tyres) and drives them on the steady skid turn
  (sim.core.skid). benchmarks/jackal_2wd.urdf is the same robot on one driven wheel a side
  at mid-wheelbase, which benchmarks/jackal_four_wheels.py drives against this one.

  Wheel limits: velocity 22.7 rad/s, so that the profile's 0.9 headroom still gives the
  published 2.0 m/s (2.0 / (0.9 x 0.098)). Clearpath publishes no motor torque: the torque
  limit of 5 N m per wheel and the <motor> line (10 N m at stall, zero at 25 rad/s) are
  assumptions that give the 17 kg robot well over 1 m/s^2 at its top speed.

  Masses [kg]: body 15.092 (solid box), wheels 0.477 each (solid cylinders r 0.098, w 0.04);
  total 17.0. Inertias are those of these solids.

  Wheel collision shapes are 1 mm thin disks in the wheel's mid-plane (the visual tyre is
  40 mm wide), so that the ground contact lies under the joint and the effective track is
  the joint spacing.
-->
<robot name="jackal">
  <material name="tyre">
    <color rgba="0.05 0.05 0.05 1"/>
  </material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.0595" rpy="0 0 0"/>
      <mass value="15.092"/>
      <inertia ixx="0.2755862083" ixy="0" ixz="0" iyy="0.3676021323" iyz="0" izz="0.5571010573"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0595" rpy="0 0 0"/>
      <geometry>
        <box size="0.508 0.43 0.185"/>
      </geometry>
      <material name="body">
        <color rgba="0.85 0.75 0.1 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0595" rpy="0 0 0"/>
      <geometry>
        <box size="0.508 0.43 0.185"/>
      </geometry>
    </collision>
  </link>

  <link name="front_left_wheel_link">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.477"/>
      <inertia ixx="0.001208877" ixy="0" ixz="0" iyy="0.002290554" iyz="0" izz="0.001208877"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.098" length="0.04"/>
      </geometry>
      <material name="tyre"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.098" length="0.001"/>
      </geometry>
    </collision>
  </link>

  <joint name="front_left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="front_left_wheel_link"/>
    <origin xyz="0.131 0.187795 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="5.0" velocity="22.7"/>
    <motor stall_torque="10.0" no_load_speed="25.0"/>
  </joint>

  <link name="rear_left_wheel_link">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.477"/>
      <inertia ixx="0.001208877" ixy="0" ixz="0" iyy="0.002290554" iyz="0" izz="0.001208877"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.098" length="0.04"/>
      </geometry>
      <material name="tyre"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.098" length="0.001"/>
      </geometry>
    </collision>
  </link>

  <joint name="rear_left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rear_left_wheel_link"/>
    <origin xyz="-0.131 0.187795 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="5.0" velocity="22.7"/>
    <motor stall_torque="10.0" no_load_speed="25.0"/>
  </joint>

  <link name="front_right_wheel_link">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.477"/>
      <inertia ixx="0.001208877" ixy="0" ixz="0" iyy="0.002290554" iyz="0" izz="0.001208877"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.098" length="0.04"/>
      </geometry>
      <material name="tyre"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.098" length="0.001"/>
      </geometry>
    </collision>
  </link>

  <joint name="front_right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="front_right_wheel_link"/>
    <origin xyz="0.131 -0.187795 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="5.0" velocity="22.7"/>
    <motor stall_torque="10.0" no_load_speed="25.0"/>
  </joint>

  <link name="rear_right_wheel_link">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.477"/>
      <inertia ixx="0.001208877" ixy="0" ixz="0" iyy="0.002290554" iyz="0" izz="0.001208877"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.098" length="0.04"/>
      </geometry>
      <material name="tyre"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.098" length="0.001"/>
      </geometry>
    </collision>
  </link>

  <joint name="rear_right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="rear_right_wheel_link"/>
    <origin xyz="-0.131 -0.187795 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="5.0" velocity="22.7"/>
    <motor stall_torque="10.0" no_load_speed="25.0"/>
  </joint>

</robot>
