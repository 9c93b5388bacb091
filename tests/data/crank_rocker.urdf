<?xml version="1.0"?>
<!--
  Test fixture: a Grashof crank-rocker four-bar (NOT a parallelogram) in the vertical x-z
  plane (joint axes along -y, gravity -z acts). Ground 0.30 m, crank 0.08 m, coupler
  0.30 m, rocker 0.20 m; one independent joint (the crank, which turns fully). The rocker
  limits (75..140 deg) contain only the "upper" assembly branch (83..133 deg), so a branch
  flip would be reported. G(q) varies with q and the velocity-product term is non-zero.
-->
<robot name="crank_rocker">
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
  <loop_closure name="crank_rocker_loop">
    <link1 name="coupler" xyz="0.30 0 0"/>
    <link2 name="rocker" xyz="0.20 0 0"/>
    <independent joints="crank_joint"/>
  </loop_closure>
</robot>
