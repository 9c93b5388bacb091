<?xml version="1.0"?>
<!-- A 4-DoF arm whose file writes pi/2 as 1.570796325 (an error of 1.8e-9 rad), the way
     exported files round it (issue 8, item 5): a base yaw about the vertical (its frame turned
     by a rounded quarter turn, so the axis is tilted by 1.8e-9 rad), then shoulder, elbow
     and wrist axes, each frame turned by a rounded quarter turn.
     tests/test_parameterization_base.py writes the same file with the exact value and
     checks that both give the same number of base parameters. Masses and inertias are
     chosen, not measured. -->
<robot name="rounded_arm">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.01 0.015 0.05"/>
      <mass value="1.2"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="0.0001" iyy="0.0045" iyz="0.0003" izz="0.002"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.11 0.005 0.01"/>
      <mass value="0.9"/>
      <inertia ixx="0.001" ixy="0.0001" ixz="0.0002" iyy="0.006" iyz="0.0001" izz="0.0058"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.09 -0.004 0.006"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="5e-05" ixz="0.0001" iyy="0.003" iyz="4e-05" izz="0.0029"/>
    </inertial>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0.0 0.01 0.03"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003" ixy="2e-05" ixz="1e-05" iyy="0.00028" iyz="3e-05" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="yaw" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.08" rpy="1.570796325 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="20" velocity="3"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0.06 0" rpy="0 0 1.570796325"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="20" velocity="3"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.2 0 0" rpy="0 0 1.570796325"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="3"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0.16 0 0" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="5" velocity="3"/>
  </joint>
</robot>
