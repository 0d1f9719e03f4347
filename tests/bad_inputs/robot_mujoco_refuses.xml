<mujoco model="bad">
  <worldbody>
    <body name="a">
      <joint name="j" type="spiral"/>
    </body>
  </worldbody>
</mujoco>
