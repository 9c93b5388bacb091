<?xml version="1.0"?>
<!-- A 3-DoF arm with a light wrist, written for the tests: base yaw (z), shoulder pitch (y)
     and a wrist roll (x, along the forearm) whose body has 2.4e-4 kg.m^2 about its axis,
     the order of a Kinova Gen3's joint 7. A payload on `wrist` (tests/test_cli.py) made the
     adaptive run diverge with a uniform Gamma_0 (see docs/gain_design.md). -->
<robot name="light_wrist_arm">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.15"/>
      <mass value="2.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="wrist">
    <inertial>
      <origin xyz="0.03 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.00015" iyz="0" izz="0.00015"/>
    </inertial>
  </link>
  <joint name="yaw" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <joint name="pitch" type="revolute">
    <parent link="upper"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
  </joint>
  <joint name="roll" type="revolute">
    <parent link="forearm"/>
    <child link="wrist"/>
    <origin xyz="0.4 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="5" velocity="6"/>
  </joint>
</robot>
