<?xml version="1.0"?>
<!-- written by cfw from data/robots/puma560.yaml (cfw analyze --mjcf-out) -->
<mujoco model="PUMA 560 (Chaudhary &amp; Saha, Table 1)">
  <compiler angle="radian"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="link1" pos="0 0 0" quat="1 0 0 0">
      <joint name="joint1" type="hinge" axis="0 0 1"/>
      <inertial pos="0 -0.054 -3.3065463576978537e-18" quat="0.7071067811865476 -0.7071067811865475 0 0" mass="10.521" diaginertia="1.612 1.612 0.5091"/>
      <body name="link2" pos="0 0 0" quat="0.7071067811865476 -0.7071067811865475 0 0">
        <joint name="joint2" type="hinge" axis="0 0 1"/>
        <inertial pos="0.14 0 0.149" quat="1 0 0 0" mass="15.761" diaginertia="0.4898 8.0783 8.2672"/>
        <body name="link3" pos="0.432 0 0.149" quat="1 0 0 0">
          <joint name="joint3" type="hinge" axis="0 0 1"/>
          <inertial pos="0 -0.197 1.206277097160143e-17" quat="0.7071067811865476 0.7071067811865475 0 0" mass="8.767" diaginertia="3.3768 3.3768 0.3009"/>
          <body name="link4" pos="0.02 0 0" quat="0.7071067811865476 0.7071067811865475 0 0">
            <joint name="joint4" type="hinge" axis="0 0 1"/>
            <inertial pos="0 3.673940397442059e-18 0.372" quat="0.7071067811865476 -0.7071067811865475 0 0" mass="1.052" diaginertia="0.181 0.1273 0.181"/>
            <body name="link5" pos="0 0 0.432" quat="0.7071067811865476 -0.7071067811865475 0 0">
              <joint name="joint5" type="hinge" axis="0 0 1"/>
              <inertial pos="0 -0.007 4.2862637970157364e-19" quat="0.7071067811865476 0.7071067811865475 0 0" mass="1.052" diaginertia="0.0735 0.1273 0.0735"/>
              <body name="link6" pos="0 0 0" quat="0.7071067811865476 0.7071067811865475 0 0">
                <joint name="joint6" type="hinge" axis="0 0 1"/>
                <inertial pos="0 0 0.037000000000000005" quat="1 0 0 0" mass="0.351" diaginertia="0.0071 0.0071 0.0141"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
