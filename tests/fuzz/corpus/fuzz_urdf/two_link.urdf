<?xml version="1.0"?>
<!-- Planar two-link arm of the paper's 2-DoF experiment: links of length 2
     rotating about z, joint limits [-pi, pi]. Each link is a thin capsule
     (a cylinder of radius 0.01 capped by two balls) so that the exact checker
     and the distance field see the same solid. -->
<robot name="two_link">
  <link name="base_link"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1" velocity="3"/>
  </joint>
  <link name="link1">
    <collision>
      <origin xyz="1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="2"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
    <collision>
      <origin xyz="2 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="2 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1" velocity="3"/>
  </joint>
  <link name="link2">
    <collision>
      <origin xyz="1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.01" length="2"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
    <collision>
      <origin xyz="2 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="2 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
