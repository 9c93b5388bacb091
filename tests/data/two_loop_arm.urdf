<?xml version="1.0"?>
<!--
  Test fixture with TWO loop closures: skewed_arm.urdf (its non-parallelogram four-bar,
  independent joints shoulder and crank) carrying on link 2 a Grashof crank-rocker (the
  crank_rocker fixture scaled by 0.5: ground 0.15 m, crank 0.04 m, coupler 0.15 m, rocker
  0.10 m; independent joint "wrist"), and on the rocker a loop-free roll joint "tool_roll"
  (axis along the rocker, out of the x-z plane) that no closure declares. Vertical x-z
  plane, gravity -z. Documented order of q: the union of the <independent> lists in order
  of first appearance, then the loop-free joints: [shoulder, crank, wrist, tool_roll].
-->
<robot name="two_loop_arm">
  <link name="base_link">
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0872664626" upper="1.3089969390" effort="10.0" velocity="20"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.12 0 0.01"/>
      <mass value="0.9"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.0118"/>
    </inertial>
    <visual>
      <origin xyz="0.1850 0.0 0"/>
      <geometry><box size="0.3700 0.02 0.02"/></geometry>
    </visual>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.37 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.9599310886" upper="2.2689280276" effort="10.0" velocity="20"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.14 0 -0.012"/>
      <mass value="0.6"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0085" iyz="0" izz="0.0084"/>
    </inertial>
    <visual>
      <origin xyz="0.1400 0.0 0"/>
      <geometry><box size="0.4000 0.02 0.02"/></geometry>
    </visual>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="0.34 0 0"/>
  </joint>
  <link name="tool"/>
  <joint name="crank" type="revolute">
    <parent link="base_link"/>
    <child link="crank_link"/>
    <origin xyz="0.03 0 -0.02"/>
    <axis xyz="0 -1 0"/>
    <limit lower="1.7453292520" upper="2.9670597284" effort="10.0" velocity="20"/>
  </joint>
  <link name="crank_link">
    <inertial>
      <origin xyz="-0.04 0 0.004"/>
      <mass value="0.25"/>
      <inertia ixx="3e-05" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.00028"/>
    </inertial>
    <visual>
      <origin xyz="-0.0450 0.0 0"/>
      <geometry><box size="0.0900 0.02 0.02"/></geometry>
    </visual>
  </link>
  <joint name="coupler" type="revolute">
    <parent link="crank_link"/>
    <child link="coupler_link"/>
    <origin xyz="-0.09 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.3262507358" upper="-0.5809214838" effort="10.0" velocity="20"/>
  </joint>
  <link name="coupler_link">
    <inertial>
      <origin xyz="0.167 0 0.003"/>
      <mass value="0.08"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="0.00075" iyz="0" izz="0.00074"/>
    </inertial>
    <visual>
      <origin xyz="0.1669 0.0 0"/>
      <geometry><box size="0.3338 0.02 0.02"/></geometry>
    </visual>
  </link>
  <loop_closure name="skewed_fourbar">
    <link1 name="link2" xyz="-0.06 0 0.015"/>
    <link2 name="coupler_link" xyz="0.3337931812 0 0"/>
    <independent joints="shoulder crank"/>
  </loop_closure>
  <!-- second loop: a crank-rocker (the crank_rocker fixture scaled by 0.5) on link 2 -->
  <joint name="wrist" type="revolute">
    <parent link="link2"/>
    <child link="wrist_crank"/>
    <origin xyz="0.10 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.5" upper="2.5" effort="5.0" velocity="20"/>
  </joint>
  <link name="wrist_crank">
    <inertial>
      <origin xyz="0.02 0 0.003"/>
      <mass value="0.05"/>
      <inertia ixx="2e-06" ixy="0" ixz="0" iyy="1.2e-05" iyz="0" izz="1.1e-05"/>
    </inertial>
  </link>
  <joint name="wrist_coupler" type="revolute">
    <parent link="wrist_crank"/>
    <child link="wrist_coupler_link"/>
    <origin xyz="0.04 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.7052603406" upper="3.7524578918" effort="5.0" velocity="20"/>
  </joint>
  <link name="wrist_coupler_link">
    <inertial>
      <origin xyz="0.075 0 -0.004"/>
      <mass value="0.06"/>
      <inertia ixx="3e-06" ixy="0" ixz="0" iyy="0.00012" iyz="0" izz="0.000118"/>
    </inertial>
  </link>
  <joint name="wrist_rocker" type="revolute">
    <parent link="link2"/>
    <child link="wrist_rocker_link"/>
    <origin xyz="0.25 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="1.3089969390" upper="2.4434609528" effort="5.0" velocity="20"/>
  </joint>
  <link name="wrist_rocker_link">
    <inertial>
      <origin xyz="0.055 0 0.004"/>
      <mass value="0.08"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="8e-05" iyz="0" izz="7.8e-05"/>
    </inertial>
  </link>
  <!-- loop-free joint, declared nowhere: appended to q; its axis leaves the plane -->
  <joint name="tool_roll" type="revolute">
    <parent link="wrist_rocker_link"/>
    <child link="gripper"/>
    <origin xyz="0.07 0 0.01"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" effort="2.0" velocity="20"/>
  </joint>
  <link name="gripper">
    <inertial>
      <origin xyz="0.02 0.012 0.015"/>
      <mass value="0.1"/>
      <inertia ixx="4e-05" ixy="2e-06" ixz="-1e-06" iyy="5e-05" iyz="3e-06" izz="4.5e-05"/>
    </inertial>
  </link>
  <joint name="gripper_tip_joint" type="fixed">
    <parent link="gripper"/>
    <child link="gripper_tip"/>
    <origin xyz="0.04 0.03 0.02"/>
  </joint>
  <link name="gripper_tip"/>
  <loop_closure name="wrist_fourbar">
    <link1 name="wrist_coupler_link" xyz="0.15 0 0"/>
    <link2 name="wrist_rocker_link" xyz="0.10 0 0"/>
    <!-- "crank" again (already declared by skewed_fourbar): the union drops it -->
    <independent joints="crank wrist"/>
  </loop_closure>
</robot>
