<?xml version="1.0"?>
<!--
  The Clearpath Jackal as the 4x4 skid-steer it is, to measure the bundled two-wheel model
  (assets/jackal.urdf) against: benchmarks/jackal_four_wheels.py drives both over BARN
  worlds. It is not a bundled robot.

  Figures as in assets/jackal.urdf (Clearpath Jackal datasheet, jackal_description): body a
  box of 508 x 430 x 185 mm from the 65 mm ground clearance up; wheel radius 0.098 m, track
  0.37559 m, wheelbase 0.262 m, four wheels of 0.477 kg; 17 kg in all (body 15.092 kg).
  Each side's two wheels are driven alike, each with half of the two-wheel model's motor per
  side: torque limit 5 N m, torque-speed line from 10 N m at stall to zero at 25 rad/s,
  velocity limit 22.7 rad/s. No pitch spheres: the four wheels carry it.

  Wheel collision shapes are 1 mm thin disks in the wheel's mid-plane, as in the bundled
  model. Inertias are those of the solids (box, cylinders r 0.098, w 0.04).
-->
<robot name="jackal">
  <material name="tyre">
    <color rgba="0.05 0.05 0.05 1"/>
  </material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.0595" rpy="0 0 0"/>
      <mass value="15.092"/>
      <inertia ixx="0.275586" ixy="0" ixz="0" iyy="0.367605" iyz="0" izz="0.557101"/>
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
