<!--
  Universal Robots UR5 (CB-series), arm only, as published in the ROS 2 ur_description package.

  SOURCE
    Repository: https://github.com/UniversalRobots/Universal_Robots_ROS2_Description
    (package ur_description, package.xml version 4.2.0 in the stored copy), files and commits:
      urdf/ur.urdf.xacro                   9d77b9858b01aca3370773ae3fb2c10ca079e607
      urdf/ur_macro.xacro                  e08e81aba13a27ab55d5bd20954583c291260822
      urdf/inc/ur_common.xacro             a0c29082ac321c44dbce0570cada824d94258ce9
      config/ur5/physical_parameters.yaml  e9efbdd6fedb0d079cc6893891d516ae539d19d7
      config/ur5/joint_limits.yaml         8ef39b34648e476d39a14745e9b8101615d8db35
      config/ur5/default_kinematics.yaml   this file was not in the stored copy of that repository;
        its values were taken from the same-named file of the ROS 1 package,
        https://github.com/ros-industrial/universal_robot ur_description/config/ur5/default_kinematics.yaml
        (commit 9238b2c4b788c43326569a60e43282aa1b1914ad, hash calib_209549117540498681).
        As far as I know the ROS 2 package ships the same file, but I did not check that here.
    The masses and centres of mass come from Universal Robots' page "DH parameters for calculations of
    kinematics and dynamics" (cited in physical_parameters.yaml).

  LICENSE
    BSD-3-Clause (ur_description package.xml: license file="LICENSE" BSD-3-Clause; the ROS 1
    ur_description says "BSD"). The meshes are under Universal Robots' own terms, but none are used here.

  AUTHORS (from package.xml and ur_macro.xacro)
    Nadia Hammoudeh Garcia, Kelsey Hawkins, G.A. vd. Hoorn, Lovro Ivanov, Mathias Ludtke, Wim Meeussen,
    Felix Messmer, Miguel Prada Sarasola, Denis Stogl, Andy Zelenak, Marvin Grosse Besselmann,
    Tristan Schnell, Vincenzo Di Pentima; yaml-config migration by Ludovic Delval; maintainers
    Felix Exner, Rune Søe-Knudsen, Universal Robots A/S.

  WHAT WAS CHANGED
    * I expanded the xacro by hand. The result should be what
      `xacro urdf/ur.urdf.xacro ur_type:=ur5 name:=ur5` gives with all other arguments at their defaults
      (tf_prefix "", safety_limits false, sim_gazebo false, sim_ignition false). A small script read the
      yaml files and printed each value with Python str(), as xacro does. I did not run xacro itself.
    * All visual and collision elements were removed (so no meshes are referenced).
    * The ros2_control element (generate_ros2_control_tag defaults to true) was removed. It holds
      hardware-interface settings, not robot data.
    * The !degrees values in joint_limits.yaml were converted to radians (as xacro does):
      360 deg = 6.283185307179586, 180 deg = 3.141592653589793 (180 deg/s is the velocity limit).
      xacro's pi is math.pi.
    * base_link_inertia uses the ur_common.xacro macro cylinder_inertial(radius 0.06, length 0.05,
      mass 4.0): ixx = iyy = 0.0833333*m*(3 r^2 + L^2) = 0.00443333156, izz = 0.5*m*r^2 = 0.0072.
      The macro's rounded 1/12 (0.0833333) was kept.
    * All other numbers are copied as published: joint origins from default_kinematics.yaml;
      inertial origins (xyz = center_of_mass, rpy = rotation) and tensors from physical_parameters.yaml.

  ODDITIES (kept as published)
    * The tensors are cylinder approximations (the source says "generated using cylinder
      approximation"), not identified values. Working back gives (radius, length) in m: shoulder
      (0.075, 0.178), upper_arm (0.06, 0.425), forearm (0.06, 0.39225), wrist_1 (0.06, 0.095),
      wrist_2 (0.06, 0.085), wrist_3 (0.0375, 0.0305). They are all positive definite and satisfy the
      triangle inequality.
    * The forearm mass is 2.33 kg, but its tensor is the cylinder for the older mass of 2.275 kg
      (izz = 0.5*2.275*0.06^2 = 0.004095).
    * The base mass of 4.0 kg is marked "This mass might be incorrect" in the source. base_link_inertia
      is fixed to the world, so it has no effect on the arm's dynamics.
    * default_kinematics.yaml is a calibration-format file. Its shoulder_lift and wrist_2 roll is
      1.570796327 (about 2e-10 more than pi/2), wrist_3 roll is 1.570796326589793, and the wrist_2 and
      wrist_3 z offsets are about -1.9e-11 and -1.7e-11 m. All are kept verbatim.
    * base_link is REP-103 aligned. base_link_inertia (the frame the chain starts from) is turned pi
      about z from it, as in the source.
-->
<robot name="ur5">
  <link name="world"/>
  <link name="base_link"/>
  <link name="base_link_inertia">
    <inertial>
      <mass value="4.0"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <inertia ixx="0.00443333156" ixy="0.0" ixz="0.0" iyy="0.00443333156" iyz="0.0" izz="0.0072"/>
    </inertial>
  </link>
  <link name="shoulder_link">
    <inertial>
      <mass value="3.7"/>
      <origin rpy="0 0 0" xyz="0.0 -0.00193 -0.02561"/>
      <inertia ixx="0.014972358333333331" ixy="0" ixz="0" iyy="0.014972358333333331" iyz="0" izz="0.01040625"/>
    </inertial>
  </link>
  <link name="upper_arm_link">
    <inertial>
      <mass value="8.393"/>
      <origin rpy="0 1.570796326794897 0" xyz="-0.2125 0.0 0.11336"/>
      <inertia ixx="0.13388583541666665" ixy="0" ixz="0" iyy="0.13388583541666665" iyz="0" izz="0.0151074"/>
    </inertial>
  </link>
  <link name="forearm_link">
    <inertial>
      <mass value="2.33"/>
      <origin rpy="0 1.570796326794897 0" xyz="-0.24225 0.0 0.0265"/>
      <inertia ixx="0.031216803515624995" ixy="0" ixz="0" iyy="0.031216803515624995" iyz="0" izz="0.004095"/>
    </inertial>
  </link>
  <link name="wrist_1_link">
    <inertial>
      <mass value="1.219"/>
      <origin rpy="0 0 0" xyz="0.0 -0.01634 -0.0018"/>
      <inertia ixx="0.002013889583333333" ixy="0" ixz="0" iyy="0.002013889583333333" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>
  <link name="wrist_2_link">
    <inertial>
      <mass value="1.219"/>
      <origin rpy="0 0 0" xyz="0.0 0.01634 -0.0018"/>
      <inertia ixx="0.0018310395833333333" ixy="0" ixz="0" iyy="0.0018310395833333333" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>
  <link name="wrist_3_link">
    <inertial>
      <mass value="0.1879"/>
      <origin rpy="0 0 0" xyz="0.0 0.0 -0.001159"/>
      <inertia ixx="8.062475833333332e-05" ixy="0" ixz="0" iyy="8.062475833333332e-05" iyz="0" izz="0.0001321171875"/>
    </inertial>
  </link>
  <joint name="base_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="world"/>
    <child link="base_link"/>
  </joint>
  <joint name="base_link-base_link_inertia" type="fixed">
    <parent link="base_link"/>
    <child link="base_link_inertia"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
  </joint>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link_inertia"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150.0" velocity="3.141592653589793"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0.10915" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.09465 -1.941303950897609e-11" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0823 -1.688001216681175e-11" rpy="1.570796326589793 3.141592653589793 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="ft_frame"/>
  <joint name="wrist_3_link-ft_frame" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="ft_frame"/>
    <origin xyz="0 0 0" rpy="3.141592653589793 0 0"/>
  </joint>
  <link name="base"/>
  <joint name="base_link-base_fixed_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
    <parent link="base_link"/>
    <child link="base"/>
  </joint>
  <link name="flange"/>
  <joint name="wrist_3-flange" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 -1.5707963267948966"/>
  </joint>
  <link name="tool0"/>
  <joint name="flange-tool0" type="fixed">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
    <parent link="flange"/>
    <child link="tool0"/>
  </joint>
</robot>
