<?xml version="1.0"?>
<!-- A small arm: a continuous waist, a revolute shoulder, a fixed bracket, a prismatic
     forearm slide and a tool flange. Analyse it with
       screwsym analyze examples/arm3.urdf (options: config 0.3 -0.5 0.2, base and tip links)
     The chain runs from base_link to tool by default. -->
<robot name="arm3">
  <link name="base_link"/>
  <link name="turret"/>
  <link name="upper_arm"/>
  <link name="bracket"/>
  <link name="forearm"/>
  <link name="tool"/>
  <joint name="waist" type="continuous">
    <parent link="base_link"/>
    <child link="turret"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0 0.05 0.1" rpy="0.2 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <joint name="bracket_mount" type="fixed">
    <parent link="upper_arm"/>
    <child link="bracket"/>
    <origin xyz="0.4 0 0" rpy="0 0.3 0.1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="bracket"/>
    <child link="forearm"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.3" effort="10" velocity="0.2"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>
</robot>
