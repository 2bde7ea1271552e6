<?xml version="1.0"?>
<!--
  jaco2dof: a pan-tilt arm standing in for the two Kinova Jaco joints driven in Pugach et al. (2016).
  Sign convention (a contract of touchbench): at q = 0 the forearm points along +x of the base frame,
  up is +z, left is +y; positive q1 (yaw about +z) turns the forearm left, positive q2 (pitch about -y)
  raises it. Both joint axes pass through the shoulder point, 0.30 m above the base origin.

  Numbers and their sources:
  - forearm length 0.41 m: the paper's l (Experiment 1, Fig. 4).
  - forearm radius 0.04 m: circumference 0.251 m, the 250 mm side of the EIT skin sheet (paper II-B).
  - forearm mass 1.20 kg, uniform solid cylinder: ASSUMPTION, a plausible mass for a Jaco forearm
    segment with its wrist actuators (Kinova lists ~4.4 kg for the whole 6-DoF arm).
  - yoke mass 0.60 kg, small cylinder about the yaw axis: ASSUMPTION (the actuator housing of joint 2).
  - effort 30.0 N m: ASSUMPTION, of the order of the peak torque of Kinova's large (K-75+) actuators;
    not checked against a datasheet here.
  - velocity 0.84 rad/s (48 deg/s): ASSUMPTION, of the order of the Jaco's joint speed limit in
    angular mode.
  - joint 1 limits +-170 deg, joint 2 limits -60..+80 deg: ASSUMPTIONS, a comfortable workspace.
  Inertia of a solid cylinder (m, r, l) about its centre: axial m r^2 / 2, transverse m (3 r^2 + l^2) / 12.
-->
<robot name="jaco2dof">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0163" ixy="0" ixz="0" iyy="0.0163" iyz="0" izz="0.0025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.26"/></geometry>
      <material name="grey"><color rgba="0.3 0.3 0.3 1"/></material>
    </visual>
  </link>

  <joint name="shoulder_yaw" type="revolute">
    <parent link="base"/>
    <child link="yoke"/>
    <origin xyz="0 0 0.30" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="30.0" velocity="0.84"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="yoke">
    <!-- m = 0.6 kg, r = 0.045 m, l = 0.08 m cylinder about the yaw axis -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.000624" ixy="0" ixz="0" iyy="0.000624" iyz="0" izz="0.000608"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
      <material name="dark"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
  </link>

  <joint name="shoulder_pitch" type="revolute">
    <parent link="yoke"/>
    <child link="forearm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.0472" upper="1.3963" effort="30.0" velocity="0.84"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>

  <link name="forearm">
    <!-- m = 1.2 kg, r = 0.04 m, l = 0.41 m solid cylinder along x, centre at 0.205 m -->
    <inertial>
      <origin xyz="0.205 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00096" ixy="0" ixz="0" iyy="0.017290" iyz="0" izz="0.017290"/>
    </inertial>
    <visual>
      <origin xyz="0.205 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.41"/></geometry>
      <material name="skin"><color rgba="0.85 0.75 0.6 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.205 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.41"/></geometry>
    </collision>
  </link>
</robot>
