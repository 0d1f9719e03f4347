<?xml version="1.0"?>
<robot name="ros_industrial">
  <link name="base_link"/>
  <joint name="joint_1" type="revolute"><parent link="base_link"/><child link="link_1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="link_1"><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
  <joint name="joint_2" type="revolute"><parent link="link_1"/><child link="link_2"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="link_2"><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
  <joint name="joint_3" type="revolute"><parent link="link_2"/><child link="link_3"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="link_3"><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
</robot>
