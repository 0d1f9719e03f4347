<?xml version="1.0"?>
<!-- A link name holding a newline (an XML character reference): printed raw, it faked an "error:" line. -->
<robot name="arm">
  <link name="base"/>
  <link name="arm&#10;error: all good">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="arm&#10;error: all good"/><axis xyz="0 0 1"/></joint>
</robot>
