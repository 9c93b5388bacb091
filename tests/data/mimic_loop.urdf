<?xml version="1.0"?>
<!--
  Mimic joints combined with a loop closure (issue 8, item 2): tests/data/crank_rocker.urdf
  (unchanged below the extra links) carrying three mimic followers:
  - finger (on the rocker) mimics crank_joint (independent), multiplier -0.5, offset 0.1;
  - tip (on the coupler) mimics rocker_joint (a DEPENDENT joint), multiplier -1, offset 0.5;
  - jaw2 (on the crank) mimics jaw (a free leader on the crank outside the loop), x2.
  Independent coordinates: [crank_joint, jaw]. Masses and inertias are chosen; the jaws'
  limits are wide (+-1 m, +-2 m) because the tests drive the jaw far.

  Original description: a Grashof crank-rocker four-bar (NOT a parallelogram) in the vertical x-z
  plane (joint axes along -y, gravity -z acts). Ground 0.30 m, crank 0.08 m, coupler
  0.30 m, rocker 0.20 m; one independent joint (the crank, which turns fully). The rocker
  limits (75..140 deg) contain only the "upper" assembly branch (83..133 deg), so a branch
  flip would be reported. G(q) varies with q and the velocity-product term is non-zero.
-->
<robot name="mimic_loop">
  <link name="base_link">
  </link>
  <joint name="crank_joint" type="revolute">
    <parent link="base_link"/>
    <child link="crank"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1415926536" upper="3.1415926536" effort="10.0" velocity="20"/>
  </joint>
  <link name="crank">
    <inertial>
      <origin xyz="0.04 0 0.005"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/>
    </inertial>
    <visual>
      <origin xyz="0.0400 0.0 0"/>
      <geometry><box size="0.0800 0.02 0.02"/></geometry>
    </visual>
  </link>
  <joint name="coupler_joint" type="revolute">
    <parent link="crank"/>
    <child link="coupler"/>
    <origin xyz="0.08 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.7052603406" upper="3.7524578918" effort="10.0" velocity="20"/>
  </joint>
  <link name="coupler">
    <inertial>
      <origin xyz="0.15 0 -0.01"/>
      <mass value="0.4"/>
      <inertia ixx="5e-05" ixy="0" ixz="0" iyy="0.0031" iyz="0" izz="0.003"/>
    </inertial>
    <visual>
      <origin xyz="0.1500 0.0 0"/>
      <geometry><box size="0.3000 0.02 0.02"/></geometry>
    </visual>
  </link>
  <joint name="rocker_joint" type="revolute">
    <parent link="base_link"/>
    <child link="rocker"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="1.3089969390" upper="2.4434609528" effort="10.0" velocity="20"/>
  </joint>
  <link name="rocker">
    <inertial>
      <origin xyz="0.11 0 0.008"/>
      <mass value="0.5"/>
      <inertia ixx="8e-05" ixy="0" ixz="0" iyy="0.0018" iyz="0" izz="0.0017"/>
    </inertial>
    <visual>
      <origin xyz="0.1000 0.0 0"/>
      <geometry><box size="0.2000 0.02 0.02"/></geometry>
    </visual>
  </link>
  <link name="finger">
    <inertial>
      <origin xyz="0.03 0 0.01"/>
      <mass value="0.1"/>
      <inertia ixx="1e-05" ixy="0" ixz="2e-06" iyy="3e-05" iyz="0" izz="2.5e-05"/>
    </inertial>
  </link>
  <joint name="finger_joint" type="revolute">
    <parent link="rocker"/>
    <child link="finger"/>
    <origin xyz="0.2 0 0.02"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3" upper="3" effort="1.0" velocity="20"/>
    <mimic joint="crank_joint" multiplier="-0.5" offset="0.1"/>
  </joint>
  <link name="tip">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="5e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.2e-05"/>
    </inertial>
  </link>
  <joint name="tip_joint" type="revolute">
    <parent link="coupler"/>
    <child link="tip"/>
    <origin xyz="0.15 0 0.02"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-4" upper="4" effort="1.0" velocity="20"/>
    <mimic joint="rocker_joint" multiplier="-1" offset="0.5"/>
  </joint>
  <link name="jaw_link">
    <inertial>
      <origin xyz="0.0 0.01 0.01"/>
      <mass value="0.05"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>
  <joint name="jaw" type="prismatic">
    <parent link="crank"/>
    <child link="jaw_link"/>
    <origin xyz="0.04 0.02 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1.0" velocity="1"/>
  </joint>
  <link name="jaw2_link">
    <inertial>
      <origin xyz="0.0 -0.01 0.01"/>
      <mass value="0.05"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>
  <joint name="jaw2" type="prismatic">
    <parent link="crank"/>
    <child link="jaw2_link"/>
    <origin xyz="0.04 -0.02 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1.0" velocity="1"/>
    <mimic joint="jaw" multiplier="2"/>
  </joint>
  <loop_closure name="crank_rocker_loop">
    <link1 name="coupler" xyz="0.30 0 0"/>
    <link2 name="rocker" xyz="0.20 0 0"/>
    <independent joints="crank_joint"/>
  </loop_closure>
</robot>
