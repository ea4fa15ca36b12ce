<?xml version="1.0"?>
<!-- A UR5-like 6-DoF arm for CDF-MPPI, authored by this project.
     Kinematics are the UR5's published Denavit-Hartenberg parameters
     (d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465,
     d6 = 0.0823 m; alpha1 = alpha4 = pi/2, alpha5 = -pi/2), joint limits
     +-2 pi, velocity limits 3.15 rad/s, efforts 150 / 28 N m. Link i's frame
     is DH frame i-1 moved by d_i along its z axis and turned by q_i about it,
     so joint i turns about z and tool0 is DH frame 6 itself (position and
     orientation): joint i's origin is Tx(a_{i-1}) Rx(alpha_{i-1}) Tz(d_i).
     This is not Universal Robots' own URDF, whose frames differ (its base is
     turned by pi about z). Collision geometry, what the exact checker judges
     by, is approximate: closed convex cylinders of the UR5's sizes written
     into meshes/ur5/ by build/bin/ur5_meshes (meshes/ur5/README.md). The
     distance field sees the robot as the capsules of ur5_capsules.yaml,
     fitted to those meshes by build/bin/fit_capsules. -->
<robot name="ur5">
  <cdf_mppi field_bodies="ur5_capsules.yaml"/>
  <link name="base_link">
    <visual>
      <geometry><mesh filename="../../meshes/ur5/base_link_base.obj"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="../../meshes/ur5/base_link_base.obj"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <link name="shoulder_link">
    <visual>
      <geometry><mesh filename="../../meshes/ur5/shoulder_link_shoulder.obj"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="../../meshes/ur5/shoulder_link_shoulder.obj"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <link name="upper_arm_link">
    <visual>
      <geometry><mesh filename="../../meshes/ur5/upper_arm_link_shoulder_housing.obj"/></geometry>
    </visual>
    <visual>
      <geometry><mesh filename="../../meshes/ur5/upper_arm_link_upper_arm_tube.obj"/></geometry>
    </visual>
    <visual>
      <geometry><mesh filename="../../meshes/ur5/upper_arm_link_elbow_housing.obj"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="../../meshes/ur5/upper_arm_link_shoulder_housing.obj"/></geometry>
    </collision>
    <collision>
      <geometry><mesh filename="../../meshes/ur5/upper_arm_link_upper_arm_tube.obj"/></geometry>
    </collision>
    <collision>
      <geometry><mesh filename="../../meshes/ur5/upper_arm_link_elbow_housing.obj"/></geometry>
    </collision>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <link name="forearm_link">
    <visual>
      <geometry><mesh filename="../../meshes/ur5/forearm_link_elbow.obj"/></geometry>
    </visual>
    <visual>
      <geometry><mesh filename="../../meshes/ur5/forearm_link_forearm_tube.obj"/></geometry>
    </visual>
    <visual>
      <geometry><mesh filename="../../meshes/ur5/forearm_link_wrist_housing.obj"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="../../meshes/ur5/forearm_link_elbow.obj"/></geometry>
    </collision>
    <collision>
      <geometry><mesh filename="../../meshes/ur5/forearm_link_forearm_tube.obj"/></geometry>
    </collision>
    <collision>
      <geometry><mesh filename="../../meshes/ur5/forearm_link_wrist_housing.obj"/></geometry>
    </collision>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0.10915" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.15"/>
  </joint>
  <link name="wrist_1_link">
    <visual>
      <geometry><mesh filename="../../meshes/ur5/wrist_1_link_wrist_1.obj"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="../../meshes/ur5/wrist_1_link_wrist_1.obj"/></geometry>
    </collision>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.09465 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.15"/>
  </joint>
  <link name="wrist_2_link">
    <visual>
      <geometry><mesh filename="../../meshes/ur5/wrist_2_link_wrist_2.obj"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="../../meshes/ur5/wrist_2_link_wrist_2.obj"/></geometry>
    </collision>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0823 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.15"/>
  </joint>
  <link name="wrist_3_link">
    <visual>
      <geometry><mesh filename="../../meshes/ur5/wrist_3_link_wrist_3.obj"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="../../meshes/ur5/wrist_3_link_wrist_3.obj"/></geometry>
    </collision>
  </link>
  <!-- DH frame 6 (a6 = alpha6 = 0): the flange. -->
  <joint name="wrist_3_link-tool0_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
