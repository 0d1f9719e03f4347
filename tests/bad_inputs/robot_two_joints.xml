<mujoco model="two">
  <worldbody>
    <body name="wrist">
      <joint name="pitch" axis="0 1 0"/>
      <joint name="yaw" axis="0 0 1"/>
      <inertial pos="0 0 0.1" mass="1" diaginertia="0.01 0.01 0.01"/>
    </body>
  </worldbody>
</mujoco>
