<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="arm">
  <xacro:include filename="arm_macros.xacro"/>
  <xacro:arm prefix=""/>
</robot>
