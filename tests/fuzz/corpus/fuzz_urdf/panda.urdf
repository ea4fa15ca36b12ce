<?xml version="1.0"?>
<!-- Franka Emika Panda for CDF-MPPI.
     Kinematics (joint origins, axes, position and velocity limits) are Franka's
     published values. Collision geometry is the project's own: capsules, each
     written as a cylinder capped by two balls, fitted by build/bin/fit_capsules
     (benchmarks/fit_capsules.cpp) so that every triangle of Franka's collision
     mesh of the link lies inside a capsule, plus a 2 mm margin. The fingers are
     held still; their capsules cover every opening from 0 to 0.04 m. -->
<robot name="panda">
  <link name="panda_link0">
    <collision>
      <origin xyz="-0.02847 -0.00005 0.03375" rpy="0 1.015323 0.001646"/>
      <geometry><cylinder radius="0.10654" length="0.06655"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.05674 -0.00010 0.01621"/>
      <geometry><sphere radius="0.10654"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.00020 -0.00001 0.05130"/>
      <geometry><sphere radius="0.10654"/></geometry>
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
      <origin xyz="0.00002 -0.02688 -0.06906" rpy="0 0.360390 -1.570604"/>
      <geometry><cylinder radius="0.07802" length="0.15144"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.00001 -0.00018 -0.13991"/>
      <geometry><sphere radius="0.07802"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.00002 -0.05358 0.00180"/>
      <geometry><sphere radius="0.07802"/></geometry>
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
      <origin xyz="-0.00007 -0.07014 0.02677" rpy="0 1.928259 -1.571047"/>
      <geometry><cylinder radius="0.07808" length="0.15290"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.00006 0.00148 0.05352"/>
      <geometry><sphere radius="0.07808"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.00009 -0.14175 0.00002"/>
      <geometry><sphere radius="0.07808"/></geometry>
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
      <origin xyz="0.04192 0.02129 -0.04011" rpy="0 0.850647 0.478635"/>
      <geometry><cylinder radius="0.07121" length="0.12291"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.00092 0.00001 -0.08064"/>
      <geometry><sphere radius="0.07121"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.08293 0.04257 0.00042"/>
      <geometry><sphere radius="0.07121"/></geometry>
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
      <origin xyz="-0.04042 0.04218 0.02162" rpy="0 1.229035 -0.806853"/>
      <geometry><cylinder radius="0.07135" length="0.12415"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.08088 0.08442 0.00082"/>
      <geometry><sphere radius="0.07135"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.00004 -0.00005 0.04243"/>
      <geometry><sphere radius="0.07135"/></geometry>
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
      <origin xyz="0.00010 0.03704 -0.11760" rpy="0 0.231209 1.577429"/>
      <geometry><cylinder radius="0.07058" length="0.24233"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.00028 0.00927 -0.23554"/>
      <geometry><sphere radius="0.07058"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.00008 0.06480 0.00034"/>
      <geometry><sphere radius="0.07058"/></geometry>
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
      <origin xyz="0.05414 0.00968 0.00272" rpy="0 1.644805 -0.040827"/>
      <geometry><cylinder radius="0.07655" length="0.06686"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.02083 0.01105 0.00519"/>
      <geometry><sphere radius="0.07655"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.08745 0.00832 0.00025"/>
      <geometry><sphere radius="0.07655"/></geometry>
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
      <origin xyz="0.01410 0.01417 0.07637" rpy="0 1.466082 0.786483"/>
      <geometry><cylinder radius="0.05126" length="0.05459"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.00508 -0.00504 0.07352"/>
      <geometry><sphere radius="0.05126"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.03327 0.03339 0.07922"/>
      <geometry><sphere radius="0.05126"/></geometry>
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
      <origin xyz="-0.00007 -0.00710 0.02560" rpy="0 1.633068 -1.571119"/>
      <geometry><cylinder radius="0.05104" length="0.13849"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.00005 0.06201 0.02991"/>
      <geometry><sphere radius="0.05104"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.00009 -0.07621 0.02129"/>
      <geometry><sphere radius="0.05104"/></geometry>
    </collision>
  </link>
  <joint name="panda_leftfinger_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
  </joint>
  <link name="panda_leftfinger">
    <collision>
      <origin xyz="0.00002 0.05225 0.02309" rpy="0 3.028169 1.580398"/>
      <geometry><cylinder radius="0.01822" length="0.03891"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.00004 0.05005 0.04242"/>
      <geometry><sphere radius="0.01822"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.00000 0.05445 0.00376"/>
      <geometry><sphere radius="0.01822"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.00002 0.01212 0.02307" rpy="0 3.019834 1.579972"/>
      <geometry><cylinder radius="0.01828" length="0.03835"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.00004 0.00980 0.04210"/>
      <geometry><sphere radius="0.01828"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.00000 0.01445 0.00403"/>
      <geometry><sphere radius="0.01828"/></geometry>
    </collision>
  </link>
  <joint name="panda_rightfinger_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
  </joint>
  <link name="panda_rightfinger">
    <collision>
      <origin xyz="-0.00004 -0.05203 0.02305" rpy="0 0.128029 1.589242"/>
      <geometry><cylinder radius="0.01834" length="0.03790"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.00000 -0.05445 0.00426"/>
      <geometry><sphere radius="0.01834"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.00009 -0.04961 0.04185"/>
      <geometry><sphere radius="0.01834"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.00006 -0.01220 0.02308" rpy="0 0.117362 1.597216"/>
      <geometry><cylinder radius="0.01827" length="0.03854"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.00000 -0.01445 0.00394"/>
      <geometry><sphere radius="0.01827"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.00012 -0.00994 0.04221"/>
      <geometry><sphere radius="0.01827"/></geometry>
    </collision>
  </link>
  <joint name="panda_grasptarget_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_grasptarget"/>
    <origin xyz="0 0 0.105" rpy="0 0 0"/>
  </joint>
  <link name="panda_grasptarget"/>
</robot>
