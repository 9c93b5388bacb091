<?xml version="1.0"?>
<!-- tests/data/continuous_arm.urdf with a <gazebo> block using namespace prefixes that no
     xmlns declares (sensor:, interface:, xacro:), as ROS-Industrial files do: urdfdom and
     Pinocchio accept it, ElementTree alone rejects it as "unbound prefix" (issue 8,
     item 5). Original description:
     A 3-DoF arm with continuous joints (issue 8, item 1): a continuous base yaw about z,
     a limited revolute shoulder about y and a continuous wrist about an unaligned axis
     (0.6, 0, 0.8), which Pinocchio parses as JointModelRevoluteUnboundedUnaligned.
     Masses and inertias are chosen, not measured: each link is a 1 kg-scale rod. -->
<robot name="gazebo_prefixes">
  <link name="base"/>
  <link name="turret">
    <inertial>
      <origin xyz="0.01 0.02 0.1"/>
      <mass value="2.0"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0.0" iyy="0.025" iyz="0.002" izz="0.01"/>
    </inertial>
  </link>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.15 0.0 0.01"/>
      <mass value="1.5"/>
      <inertia ixx="0.003" ixy="0.0" ixz="0.0005" iyy="0.012" iyz="0.0" izz="0.011"/>
    </inertial>
  </link>
  <link name="wrist">
    <inertial>
      <origin xyz="0.05 0.01 0.0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0008" ixy="0.0001" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.0009"/>
    </inertial>
  </link>
  <link name="tool"/>
  <joint name="yaw" type="continuous">
    <parent link="base"/>
    <child link="turret"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.2" rpy="0.1 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="50" velocity="3"/>
  </joint>
  <joint name="wrist_roll" type="continuous">
    <parent link="upper_arm"/>
    <child link="wrist"/>
    <origin xyz="0.3 0 0" rpy="0 0.2 0"/>
    <axis xyz="0.6 0 0.8"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="wrist"/>
    <child link="tool"/>
    <origin xyz="0.1 0 0"/>
  </joint>
  <gazebo reference="tool">
    <sensor:camera name="tool_camera">
      <sensor:imageSize>640 480</sensor:imageSize>
      <controller:gazebo_ros_camera name="cam" plugin="libgazebo_ros_camera.so">
        <interface:camera name="cam_iface"/>
      </controller:gazebo_ros_camera>
    </sensor:camera>
    <material xacro:if="true">Gazebo/Grey</material>
  </gazebo>
</robot>
