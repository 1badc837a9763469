<?xml version="1.0"?>
<!--
  The Clearpath Jackal as a differential-drive robot on two wheels, to measure the bundled
  4x4 skid-steer (assets/jackal.urdf) against: benchmarks/jackal_four_wheels.py drives both
  over BARN worlds. It is not a bundled robot.

  Frames follow REP 103 (x forward, y left, z up). base_link sits on the wheel axle, midway
  between the wheels (the point the planner steers), one wheel radius above the floor.

  Figures from the manufacturer's published specifications (Clearpath Jackal datasheet and
  the jackal_description / jackal_control packages):
    external dimensions L x W x H 508 x 430 x 250 mm; mass 17 kg; maximum payload 20 kg
    maximum speed 2.0 m/s (jackal_control: linear max_velocity 2.0 m/s)
    ground clearance 65 mm
    wheel radius 0.098 m, track 0.37559 m, wheelbase 0.262 m, four wheels of 0.477 kg.
  The real Jackal is a 4x4 skid-steer; here each side's two wheels are one driven wheel at
  mid-wheelbase (their two masses together), and two low-friction spheres at the front and
  back axles, 1 mm off the floor, keep it from pitching. Skid-steer scrub is not modelled
  (docs/driving.md has the two models' numbers).
  The body is a box of the published external dimensions from the ground clearance up, so
  that, seen from above, it covers all four wheels and the bumpers.

  Wheel limits: velocity 22.7 rad/s, so that the profile's 0.9 headroom still gives the
  published 2.0 m/s (2.0 / (0.9 x 0.098)). Clearpath publishes no motor torque: the torque
  limit of 10 N m per side and the <motor> line (20 N m at stall, zero at 25 rad/s) are
  assumptions that give the 17 kg robot well over 1 m/s^2 at its top speed.

  Masses [kg]: body 15.052 (solid box), driven wheels 0.954 each (solid cylinders r 0.098,
  w 0.04), pitch spheres 0.02 each; total 17.0. Inertias are those of these solids.

  Wheel collision shapes are 1 mm thin disks in the wheel's mid-plane (the visual tyre is
  40 mm wide), so that the ground contact lies under the joint and the effective track is
  the joint spacing.
-->
<robot name="jackal">
  <material name="tyre">
    <color rgba="0.05 0.05 0.05 1"/>
  </material>
  <material name="caster">
    <color rgba="0.7 0.7 0.7 1"/>
  </material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.0595" rpy="0 0 0"/>
      <mass value="15.052"/>
      <inertia ixx="0.2748557917" ixy="0" ixz="0" iyy="0.3666278357" iyz="0" izz="0.5556245107"/>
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

  <link name="left_wheel_link">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.954"/>
      <inertia ixx="0.002417754" ixy="0" ixz="0" iyy="0.004581108" iyz="0" izz="0.002417754"/>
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

  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel_link"/>
    <origin xyz="0 0.187795 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10.0" velocity="22.7"/>
    <motor stall_torque="20.0" no_load_speed="25.0"/>
  </joint>

  <link name="right_wheel_link">
    <contact>
      <lateral_friction value="1.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.954"/>
      <inertia ixx="0.002417754" ixy="0" ixz="0" iyy="0.004581108" iyz="0" izz="0.002417754"/>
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

  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel_link"/>
    <origin xyz="0 -0.187795 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="10.0" velocity="22.7"/>
    <motor stall_torque="20.0" no_load_speed="25.0"/>
  </joint>

  <link name="caster_front_link">
    <contact>
      <lateral_friction value="0.01"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="7.5272e-05" ixy="0" ixz="0" iyy="7.5272e-05" iyz="0" izz="7.5272e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.097"/>
      </geometry>
      <material name="caster"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.097"/>
      </geometry>
    </collision>
  </link>

  <joint name="caster_front_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_front_link"/>
    <origin xyz="0.131 0 0" rpy="0 0 0"/>
  </joint>

  <link name="caster_back_link">
    <contact>
      <lateral_friction value="0.01"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="7.5272e-05" ixy="0" ixz="0" iyy="7.5272e-05" iyz="0" izz="7.5272e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.097"/>
      </geometry>
      <material name="caster"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.097"/>
      </geometry>
    </collision>
  </link>

  <joint name="caster_back_joint" type="fixed">
    <parent link="base_link"/>
    <child link="caster_back_link"/>
    <origin xyz="-0.131 0 0" rpy="0 0 0"/>
  </joint>

</robot>
