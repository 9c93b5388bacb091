<?xml version="1.0"?>
<!-- tests/data/light_wrist_arm.urdf without any <inertial>: the kinematics of a ROS-Industrial
     support package (no masses), for the tests of URDFs without inertial data. -->
<robot name="massless_arm">
  <link name="base"/>
  <link name="upper">
  </link>
  <link name="forearm">
  </link>
  <link name="wrist">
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
