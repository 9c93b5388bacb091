<?xml version="1.0"?>
<!--
  Test fixture: the MIT arm's topology with a NON-parallelogram four-bar, in the vertical
  x-z plane (joint axes along -y, gravity -z acts). The crank axis is offset from the
  shoulder by (0.03, -0.02) m, the crank (0.09 m) and link 2's rear extension
  (-0.06, 0.015) m differ, and the coupler (0.33379 m) is not parallel to link 1; the loop
  closes at q = [40, 135] deg with elbow 80 deg; the elbow limits (55..130 deg) keep
  the transmission away from its dead centres (|G| < 7). Independent joints: shoulder
  and crank; G(q) varies with q.
-->
<robot name="skewed_arm">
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
</robot>
