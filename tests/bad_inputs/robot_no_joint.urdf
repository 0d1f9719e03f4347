<?xml version="1.0"?>
<robot name="still">
  <link name="base"/>
</robot>
