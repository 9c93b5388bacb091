<?xml version="1.0"?>
<!-- Mimic-joint fixture (issue 8, item 2). Tree: shoulder (revolute z) -> elbow (revolute y,
     a LEADER) -> wrist (revolute y, mimics elbow with multiplier -0.5 and offset 0.2 rad)
     -> roll (CONTINUOUS about x, mimics wrist with multiplier 2 and offset -0.1: a chain,
     so roll = 2 (-0.5 elbow + 0.2) - 0.1 = -elbow + 0.3) -> hand, carrying three
     prismatic fingers: finger_l (a free LEADER), finger_r (mimics finger_l, multiplier -1)
     and pad (mimics finger_l, multiplier 0.5, offset 0.01 m). Reduced coordinates:
     [shoulder, elbow, finger_l]; the tree has 7. pad's limits [0, 0.02] narrow finger_l
     to [0, 0.02]. Masses and inertias are chosen, not measured. -->
<robot name="mimic_arm">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.01 0.02 0.15"/>
      <mass value="2.0"/>
      <inertia ixx="0.03" ixy="0.001" ixz="0.002" iyy="0.028" iyz="0.001" izz="0.01"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.12 0.01 0.02"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0.0005" ixz="0.001" iyy="0.015" iyz="0.0002" izz="0.014"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.06 -0.01 0.0"/>
      <mass value="0.8"/>
      <inertia ixx="0.002" ixy="0.0001" ixz="0.0003" iyy="0.004" iyz="0.0001" izz="0.0035"/>
    </inertial>
  </link>
  <link name="hand">
    <inertial>
      <origin xyz="0.03 0.0 0.01"/>
      <mass value="0.5"/>
      <inertia ixx="0.0009" ixy="0.0001" ixz="0.0" iyy="0.0008" iyz="5e-05" izz="0.0007"/>
    </inertial>
  </link>
  <link name="finger_l">
    <inertial>
      <origin xyz="0.02 0.005 0.0"/>
      <mass value="0.05"/>
      <inertia ixx="2e-05" ixy="1e-06" ixz="0.0" iyy="1.5e-05" iyz="0.0" izz="1.8e-05"/>
    </inertial>
  </link>
  <link name="finger_r">
    <inertial>
      <origin xyz="0.02 -0.005 0.0"/>
      <mass value="0.05"/>
      <inertia ixx="2e-05" ixy="-1e-06" ixz="0.0" iyy="1.5e-05" iyz="0.0" izz="1.8e-05"/>
    </inertial>
  </link>
  <link name="pad">
    <inertial>
      <origin xyz="0.01 0.0 0.003"/>
      <mass value="0.02"/>
      <inertia ixx="5e-06" ixy="0.0" ixz="1e-07" iyy="6e-06" iyz="0.0" izz="4e-06"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.3" rpy="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="30" velocity="3"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0.25 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="3"/>
    <mimic joint="elbow" multiplier="-0.5" offset="0.2"/>
  </joint>
  <joint name="roll" type="continuous">
    <parent link="link3"/><child link="hand"/>
    <origin xyz="0.12 0 0" rpy="0 0.3 0"/><axis xyz="1 0 0"/>
    <mimic joint="wrist" multiplier="2" offset="-0.1"/>
  </joint>
  <joint name="finger_l_joint" type="prismatic">
    <parent link="hand"/><child link="finger_l"/>
    <origin xyz="0.06 0.01 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <joint name="finger_r_joint" type="prismatic">
    <parent link="hand"/><child link="finger_r"/>
    <origin xyz="0.06 -0.01 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.04" upper="0" effort="20" velocity="0.2"/>
    <mimic joint="finger_l_joint" multiplier="-1"/>
  </joint>
  <joint name="pad_joint" type="prismatic">
    <parent link="hand"/><child link="pad"/>
    <origin xyz="0.08 0 0.01"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.02" effort="5" velocity="0.1"/>
    <mimic joint="finger_l_joint" multiplier="0.5" offset="0.01"/>
  </joint>
</robot>
