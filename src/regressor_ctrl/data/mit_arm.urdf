<?xml version="1.0"?>
<!--
  The MIT semi-direct-drive arm of Slotine & Li (1988) as a spanning tree plus one loop
  closure (<loop_closure>, read by regressor_ctrl; urdfdom and Pinocchio ignore it).

  Motion in the x-y plane, every joint axis along z, gravity along -z: no gravity torque.
  Coordinates: q1 = shoulder (motor 1), q2 = crank (motor 2) = ABSOLUTE angle of link 2.
  Tree:   base_link -shoulder-> link1 -elbow (= q2 - q1)-> link2 (with a rear extension)
          base_link -crank (= q2)-> crank -coupler (= q1 - q2)-> coupler (parallel to link1)
  Loop:   coupler tip (0.37, 0, 0) == tip of link2's rear extension (-0.05, 0, 0).

  Paper values (section 3.1): link lengths 0.37 m / 0.34 m, masses 0.9 kg / 0.6 kg,
  elbow range 39..139 deg, 9 N.m per motor, horizontal plane.
  Chosen values (the paper gives none) make a = [a1..a4] equal the drawing values
  [0.11, 0.0285, 0.033, 0] kg.m^2 to 0.03 %; see docs/urdf.md for the derivation.
-->
<robot name="mit_arm">
  <material name="frame"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="aluminium"><color rgba="0.78 0.80 0.84 1"/></material>
  <material name="motor"><color rgba="0.15 0.15 0.15 1"/></material>
  <material name="linkage"><color rgba="0.85 0.45 0.10 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0 0 -0.10"/>
      <geometry><cylinder radius="0.07" length="0.16"/></geometry>
      <material name="frame"/>
    </visual>
  </link>

  <!-- ===== motor 1 and link 1 ===== -->
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="3.141592653589793" effort="9.0" velocity="20.0"/>
  </joint>

  <link name="link1">
    <!-- paper: 0.9 kg, 0.37 m. chosen: centroid 0.10 m from the shoulder (motor hub),
         Izz about the centroid 0.01058 kg.m^2 -->
    <inertial>
      <origin xyz="0.10 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.01058" iyz="0" izz="0.01058"/>
    </inertial>
    <visual>
      <origin xyz="0.185 0 0"/>
      <geometry><box size="0.37 0.03 0.02"/></geometry>
      <material name="aluminium"/>
    </visual>
  </link>

  <joint name="motor1_rotor_joint" type="fixed">
    <parent link="link1"/>
    <child link="motor1_rotor"/>
    <origin xyz="0 0 0"/>
  </joint>

  <link name="motor1_rotor">
    <!-- chosen: rotor inertia 0.006 kg.m^2 about the motor axis (on the axis: its mass
         adds no inertia about z) -->
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0035" ixy="0" ixz="0" iyy="0.0035" iyz="0" izz="0.006"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05"/>
      <geometry><cylinder radius="0.05" length="0.05"/></geometry>
      <material name="motor"/>
    </visual>
  </link>

  <!-- ===== link 2 (driven through the four-bar) ===== -->
  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.37 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- paper: relative angle q2 - q1 in 39..139 deg -->
    <limit lower="0.6806784082777885" upper="2.426007660272118" effort="0" velocity="20.0"/>
  </joint>

  <link name="link2">
    <!-- paper: 0.6 kg, 0.34 m from the elbow to the tip. chosen: a rear extension of
         0.05 m behind the elbow; centroid h2 = 0.1507 m on the link axis (delta = 0),
         Izz about the centroid J2 = 0.00846 kg.m^2 -->
    <inertial>
      <origin xyz="0.1507 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00005" ixy="0" ixz="0" iyy="0.00846" iyz="0" izz="0.00846"/>
    </inertial>
    <visual>
      <origin xyz="0.145 0 0.025"/>
      <geometry><box size="0.39 0.025 0.02"/></geometry>
      <material name="aluminium"/>
    </visual>
  </link>

  <joint name="end_effector_joint" type="fixed">
    <parent link="link2"/>
    <child link="end_effector"/>
    <origin xyz="0.34 0 0"/>
  </joint>

  <link name="end_effector">
    <visual>
      <origin xyz="0 0 0.025"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="motor"/>
    </visual>
  </link>

  <!-- ===== motor 2, crank ("b") and coupler ("a") ===== -->
  <joint name="crank" type="revolute">
    <parent link="base_link"/>
    <child link="crank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- q2 = q1 + (q2 - q1): -90 + 39 .. 180 + 139 deg -->
    <limit lower="-0.8901179185171081" upper="5.567600313861911" effort="9.0" velocity="20.0"/>
  </joint>

  <link name="crank">
    <!-- chosen: crank length ra = 0.05 m (its tip at ra * e(q2 + pi), parallel to link2's
         rear extension), 0.2 kg, centroid 0.02 m from the axis, Izz about the centroid
         0.0002 kg.m^2, so Jb = 0.0002 + 0.2 * 0.02^2 = 0.00028 kg.m^2 about the axis -->
    <inertial>
      <origin xyz="-0.02 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
    <visual>
      <origin xyz="-0.025 0 0.05"/>
      <geometry><box size="0.07 0.03 0.015"/></geometry>
      <material name="linkage"/>
    </visual>
  </link>

  <joint name="motor2_rotor_joint" type="fixed">
    <parent link="crank"/>
    <child link="motor2_rotor"/>
    <origin xyz="0 0 0"/>
  </joint>

  <link name="motor2_rotor">
    <!-- chosen: same motor type as motor 1 (0.006 kg.m^2 about the axis) -->
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0035" ixy="0" ixz="0" iyy="0.0035" iyz="0" izz="0.006"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.12"/>
      <geometry><cylinder radius="0.05" length="0.05"/></geometry>
      <material name="motor"/>
    </visual>
  </link>

  <joint name="coupler" type="revolute">
    <parent link="crank"/>
    <child link="coupler"/>
    <origin xyz="-0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- the coupler stays parallel to link 1: q1 - q2 in -139..-39 deg -->
    <limit lower="-2.426007660272118" upper="-0.6806784082777885" effort="0" velocity="20.0"/>
  </joint>

  <link name="coupler">
    <!-- chosen: a uniform 0.37 m bar of 0.05 kg: centroid ha = 0.185 m from its pivot on
         the crank, Ja = 0.05 * 0.37^2 / 12 = 0.00057042 kg.m^2 -->
    <inertial>
      <origin xyz="0.185 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0.000001" ixy="0" ixz="0" iyy="0.00057042" iyz="0" izz="0.00057042"/>
    </inertial>
    <visual>
      <origin xyz="0.185 0 0.05"/>
      <geometry><box size="0.37 0.015 0.01"/></geometry>
      <material name="linkage"/>
    </visual>
  </link>

  <!-- Loop closure (regressor_ctrl schema, see docs/urdf.md): the point xyz of link1
       (in that link's frame) coincides with the point xyz of link2 (in its frame);
       the independent joints are the actuated coordinates, in the order of q. -->
  <loop_closure name="fourbar">
    <link1 name="link2" xyz="-0.05 0 0"/>
    <link2 name="coupler" xyz="0.37 0 0"/>
    <independent joints="shoulder crank"/>
  </loop_closure>
</robot>
