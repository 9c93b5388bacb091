<!-- A small fixed-base arm in MJCF for RobotModel.from_mjcf and the MuJoCo plant
     (tests/test_dynamics_mjcf.py, tests/test_simulation_mujoco_plant.py): a vertical yaw
     joint, two pitch joints, explicit inertials (no meshes), one site at the tip. -->
<mujoco model="three_link_arm">
  <compiler angle="radian"/>
  <worldbody>
    <body name="base" pos="0 0 0.1">
      <inertial pos="0 0 0" mass="2.0" diaginertia="0.01 0.01 0.01"/>
      <body name="link1" pos="0 0 0.05">
        <joint name="yaw" type="hinge" axis="0 0 1"/>
        <inertial pos="0.01 0.0 0.1" quat="0.9659 0 0.2588 0" mass="1.2"
                  diaginertia="0.011 0.010 0.003"/>
        <body name="link2" pos="0 0 0.2">
          <joint name="pitch1" type="hinge" axis="0 1 0"/>
          <inertial pos="0.15 0.01 0.0" mass="0.9" diaginertia="0.002 0.008 0.0075"/>
          <body name="link3" pos="0.3 0 0" quat="0.9239 0.3827 0 0">
            <joint name="pitch2" type="hinge" axis="0 1 0"/>
            <inertial pos="0.12 0.0 0.005" mass="0.5" diaginertia="0.0008 0.003 0.0028"/>
            <site name="tip" pos="0.25 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
