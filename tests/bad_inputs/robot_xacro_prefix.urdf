<?xml version="1.0"?>
<!-- expanded from arm.xacro? No: ${arm_prefix} below is still a xacro expression -->
<robot xmlns:x="http://ros.org/wiki/xacro" name="arm">
  <link name="base"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="${arm_prefix}link1"/><axis xyz="0 0 1"/></joint>
</robot>
