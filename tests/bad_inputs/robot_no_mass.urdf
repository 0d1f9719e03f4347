<?xml version="1.0"?>
<robot name="bad">
  <link name="base"/>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
  <link name="a"><visual><geometry><box size="1 1 1"/></geometry></visual></link>
</robot>
