<?xml version="1.0"?>
<robot name="linkage_gripper_arm">
  <!-- Test fixture (written for regressor_ctrl): a 2-DoF arm carrying a parallel-linkage
       gripper made of mimic joints, as vendors write them. Each finger has an outer and
       an inner knuckle on pivots 1 cm apart (both followers of finger_joint, multiplier
       1) and a tip (multiplier -1). After the mimic reduction the knuckles' columns of
       the regressor are independent but nearly parallel: the scaled singular values
       1.6e-4 and 1.2e-4 sit next to the former fixed rank tolerance 1e-4. The elbow and
       palm rotations are written as 1.5707963267948966; tests write them rounded. -->
  <link name="base"/>
  <link name="upper">
    <inertial><origin xyz="0.1 0 0.05"/><mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="0.8" effort="10" velocity="2"/>
  </joint>
  <link name="forearm">
    <inertial><origin xyz="0.1 0.01 0"/><mass value="0.6"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="forearm"/>
    <origin xyz="0.2 0 0.05" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="0.8" effort="10" velocity="2"/>
  </joint>
  <link name="palm">
    <inertial><origin xyz="0 0 0.02"/><mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <joint name="palm_mount" type="fixed">
    <parent link="forearm"/><child link="palm"/>
    <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/><axis xyz="1 0 0"/>
  </joint>
  <link name="left_outer">
    <inertial><origin xyz="0 0.005 0.02"/><mass value="0.02"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
  </link>
  <joint name="finger_joint" type="revolute">
    <parent link="palm"/><child link="left_outer"/>
    <origin xyz="0 0.03 0.05" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.8" effort="10" velocity="2"/>
  </joint>
  <link name="left_inner">
    <inertial><origin xyz="0 0.005 0.02"/><mass value="0.02"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
  </link>
  <joint name="left_inner_joint" type="revolute">
    <parent link="palm"/><child link="left_inner"/>
    <origin xyz="0 0.019999999999999997 0.060000000000000005" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.8" effort="10" velocity="2"/>
    <mimic joint="finger_joint" multiplier="1"/>
  </joint>
  <link name="left_tip">
    <inertial><origin xyz="0 -0.003 0.01"/><mass value="0.01"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
  </link>
  <joint name="left_tip_joint" type="revolute">
    <parent link="left_outer"/><child link="left_tip"/>
    <origin xyz="0 0.0 0.045" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.8" effort="10" velocity="2"/>
    <mimic joint="finger_joint" multiplier="-1"/>
  </joint>
  <link name="right_outer">
    <inertial><origin xyz="0 -0.005 0.02"/><mass value="0.02"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
  </link>
  <joint name="right_outer_joint" type="revolute">
    <parent link="palm"/><child link="right_outer"/>
    <origin xyz="0 -0.03 0.05" rpy="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="-0.1" upper="0.8" effort="10" velocity="2"/>
    <mimic joint="finger_joint" multiplier="1"/>
  </joint>
  <link name="right_inner">
    <inertial><origin xyz="0 -0.005 0.02"/><mass value="0.02"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="2e-06" iyz="0" izz="2e-06"/></inertial>
  </link>
  <joint name="right_inner_joint" type="revolute">
    <parent link="palm"/><child link="right_inner"/>
    <origin xyz="0 -0.019999999999999997 0.060000000000000005" rpy="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="-0.1" upper="0.8" effort="10" velocity="2"/>
    <mimic joint="finger_joint" multiplier="1"/>
  </joint>
  <link name="right_tip">
    <inertial><origin xyz="0 0.003 0.01"/><mass value="0.01"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/></inertial>
  </link>
  <joint name="right_tip_joint" type="revolute">
    <parent link="right_outer"/><child link="right_tip"/>
    <origin xyz="0 -0.0 0.045" rpy="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="-0.1" upper="0.8" effort="10" velocity="2"/>
    <mimic joint="finger_joint" multiplier="-1"/>
  </joint>
</robot>
