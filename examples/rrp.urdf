<?xml version="1.0"?>
<!--
  The 3-DOF RRP arm of T. Yaren and S. Küçük (2019), the seed arm of examples/rrp.yaml, written as
  URDF: the same numbers, the same link frames (each link frame is the modified-DH frame i, so the
  centres of mass and inertia tensors are those of rrp.yaml).  Joint origins follow from the DH rows
  Rx(alpha) Tx(a) Rz(theta) Tz(d): xyz = (a, 0, 0) + Rx(alpha) (0, 0, d), rpy = (alpha, 0, 0).
  The quarter turns are written as the doubles nearest to ±pi/2, which rrpgen reads as exact.
  Gravity: URDF's default, (0, 0, -9.81) in the base link's frame, as in rrp.yaml.
  License: as rrpgen (MIT).
-->
<robot name="rrp">
  <link name="base"/>

  <joint name="theta1" type="continuous">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 -0.2"/>
      <mass value="4.0"/>
      <inertia ixx="0.06" iyy="0.06" izz="0.02" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <joint name="theta2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 -0.15 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 -0.075"/>
      <mass value="2.5"/>
      <inertia ixx="0.01" iyy="0.012" izz="0.008" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <joint name="d3" type="prismatic">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.5" effort="100" velocity="1"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 -0.25"/>
      <mass value="1.5"/>
      <inertia ixx="0.032" iyy="0.032" izz="0.002" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
</robot>
