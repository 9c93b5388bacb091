<?xml version="1.0"?>
<!--
  Test fixture: one revolute joint (turn, about z) carrying one prismatic joint (slide,
  along the arm's x axis, 0.3 m out); horizontal plane, so gravity does no work. Joint 1
  is an angle (errors in deg), joint 2 a length (errors in mm).
-->
<robot name="turn_slide">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="2.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
  <link name="carriage"><inertial><origin xyz="0 0 0"/><mass value="1.0"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
  <joint name="turn" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <joint name="slide" type="prismatic"><parent link="arm"/><child link="carriage"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.2" effort="100" velocity="1"/></joint>
</robot>
