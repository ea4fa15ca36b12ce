<?xml version="1.0"?>
<!-- Franka Emika Panda for CDF-MPPI.
     Kinematics (joint origins, axes, position and velocity limits) are Franka's
     published values. Collision geometry, what the exact checker judges by, is
     the convex hull of Franka's collision mesh of each link, generated into
     meshes/panda/ by build/bin/convex_meshes (meshes/panda/README.md). The
     fingers are prismatic as in Franka's description (the second mimics the
     first) and held open at 0.04 m unless the user says otherwise. The
     distance field sees the robot as the capsules of panda_capsules.yaml,
     fitted to those meshes by build/bin/fit_capsules. -->
<robot name="panda">
  <cdf_mppi field_bodies="panda_capsules.yaml">
    <held_joint name="panda_finger_joint1" value="0.04"/>
  </cdf_mppi>
  <link name="panda_link0">
    <collision>
      <geometry><mesh filename="../../meshes/panda/link0.obj"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link1">
    <collision>
      <geometry><mesh filename="../../meshes/panda/link1.obj"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8326" upper="1.8326" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link2">
    <collision>
      <geometry><mesh filename="../../meshes/panda/link2.obj"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link3">
    <collision>
      <geometry><mesh filename="../../meshes/panda/link3.obj"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="0.0" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link4">
    <collision>
      <geometry><mesh filename="../../meshes/panda/link4.obj"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="87" velocity="2.61"/>
  </joint>
  <link name="panda_link5">
    <collision>
      <geometry><mesh filename="../../meshes/panda/link5.obj"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0873" upper="3.8223" effort="87" velocity="2.61"/>
  </joint>
  <link name="panda_link6">
    <collision>
      <geometry><mesh filename="../../meshes/panda/link6.obj"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="87" velocity="2.61"/>
  </joint>
  <link name="panda_link7">
    <collision>
      <geometry><mesh filename="../../meshes/panda/link7.obj"/></geometry>
    </collision>
  </link>
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="panda_link8"/>
  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>
  <link name="panda_hand">
    <collision>
      <geometry><mesh filename="../../meshes/panda/hand.obj"/></geometry>
    </collision>
  </link>
  <joint name="panda_finger_joint1" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <link name="panda_leftfinger">
    <collision>
      <geometry><mesh filename="../../meshes/panda/finger.obj"/></geometry>
    </collision>
  </link>
  <joint name="panda_finger_joint2" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="panda_finger_joint1"/>
  </joint>
  <link name="panda_rightfinger">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
      <geometry><mesh filename="../../meshes/panda/finger.obj"/></geometry>
    </collision>
  </link>
  <joint name="panda_grasptarget_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_grasptarget"/>
    <origin xyz="0 0 0.105" rpy="0 0 0"/>
  </joint>
  <link name="panda_grasptarget"/>
</robot>
