<?xml version="1.0"?>
<robot name="scheme">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="0.5"/></joint>
  <link name="a">
    <inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.05"/></inertial>
    <collision><geometry><mesh filename="http://example.org/arm.stl"/></geometry></collision>
  </link>
</robot>
