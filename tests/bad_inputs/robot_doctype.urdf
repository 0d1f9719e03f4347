<?xml version="1.0"?>
<!DOCTYPE robot [
  <!ENTITY mass "1">
]>
<robot name="doc">
  <link name="base"/>
</robot>
