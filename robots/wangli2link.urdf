<?xml version="1.0"?>
<!--
  wangli2link: the planar two-link arm of Wang and Li (2010), section VI-A (two Amtec PowerCube modules),
  with a 6-axis F/T sensor between the last joint and the end-effector and a tactile pad at the tip.
  It moves in the vertical x-z plane. Sign convention (a contract of touchbench): both joint axes are +y;
  at q = 0 both links point along +x; positive q turns a link from +x toward -z (down). The start pose
  q = (0, 90 deg) has link 1 horizontal and link 2 pointing straight down at the skin.

  Numbers and their sources:
  - a1 = 0.38 m, m1 = 1.8 kg, m2 = 0.8 kg: Wang and Li VI-A, legible in our copy.
  - a2 = 0.81 m: CHOSEN. Our copy reads "a =.81m"; it drops the digit 0 throughout (a1 reads ".38m", the
    80 mm path "8 mm"), so ".81" reads as 0.81 the way ".38" reads as 0.38. Another lost digit
    (0.281, 0.481 m) cannot be excluded.
  - links as uniform solid cylinders, radii 0.04 m and 0.03 m: ASSUMPTION. Inertia of a solid cylinder
    (m, r, l) about its centre: axial m r^2 / 2, transverse m (3 r^2 + l^2) / 12.
  - effort 40 N m, velocity 2.0 rad/s, limits +-90 deg (joint 1) and -150..+150 deg (joint 2): ASSUMPTIONS
    (of the order of PowerCube PR-110 modules; not checked against a datasheet).
  - tool (F/T sensor + tactile pad) 0.10 kg, its contact surface a sphere of radius 0.03 m round a point
    0.03 m past the sensor: ASSUMPTION (the paper's pad is "arc-like"; no dimensions given).
  Only the tool collides: the links carry visuals only, so the skin is touched by the pad alone.
-->
<robot name="wangli2link">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.42" ixy="0" ixz="0" iyy="0.42" iyz="0" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="1.0"/></geometry>
      <material name="grey"><color rgba="0.3 0.3 0.3 1"/></material>
    </visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 1.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="40.0" velocity="2.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="link1">
    <!-- m = 1.8 kg, r = 0.04 m, l = 0.38 m along x -->
    <inertial>
      <origin xyz="0.19 0 0" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.00144" ixy="0" ixz="0" iyy="0.02238" iyz="0" izz="0.02238"/>
    </inertial>
    <visual>
      <origin xyz="0.19 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.04" length="0.38"/></geometry>
      <material name="blue"><color rgba="0.2 0.3 0.7 1"/></material>
    </visual>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.38 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.618" upper="2.618" effort="40.0" velocity="2.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="link2">
    <!-- m = 0.8 kg, r = 0.03 m, l = 0.81 m along x -->
    <inertial>
      <origin xyz="0.405 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.00036" ixy="0" ixz="0" iyy="0.04392" iyz="0" izz="0.04392"/>
    </inertial>
    <visual>
      <origin xyz="0.405 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.03" length="0.81"/></geometry>
      <material name="blue"><color rgba="0.2 0.3 0.7 1"/></material>
    </visual>
  </link>

  <!-- The F/T sensor: a fixed joint between the last link and the tool (PyBullet reports its reaction). -->
  <joint name="ft_mount" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="0.81 0 0" rpy="0 0 0"/>
  </joint>

  <link name="tool">
    <!-- m = 0.10 kg solid sphere r = 0.03 m centred 0.03 m past the sensor: I = 2 m r^2 / 5 -->
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.10"/>
      <inertia ixx="0.000036" ixy="0" ixz="0" iyy="0.000036" iyz="0" izz="0.000036"/>
    </inertial>
    <visual>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="pad"><color rgba="0.9 0.8 0.2 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
</robot>
