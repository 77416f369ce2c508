<?xml version="1.0"?>
<!-- cpt_arm6: generated from arm6.xml by tools/mjcf_to_urdf.py; the same kinematics and inertias as URDF -->
<robot name="cpt_arm6">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0" />
      <mass value="2.54469004941" />
      <inertia ixx="0.00727357239122" iyy="0.00727357239122" izz="0.0103059947001" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.09" length="0.1" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.09" length="0.1" />
      </geometry>
    </collision>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.125" rpy="0 0 0" />
      <mass value="4" />
      <inertia ixx="0.0257" iyy="0.0257" izz="0.0098" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.125" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.07" length="0.25" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.125" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.07" length="0.25" />
      </geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link" />
    <child link="link1" />
    <origin xyz="0 0 0.1" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-2.96706" upper="2.96706" effort="150" velocity="3.0" />
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.175" rpy="0 0 0" />
      <mass value="3" />
      <inertia ixx="0.0325" iyy="0.0325" izz="0.00375" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.185" rpy="3.14159265359 0 0" />
      <geometry>
        <cylinder radius="0.05" length="0.33" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.185" rpy="3.14159265359 0 0" />
      <geometry>
        <cylinder radius="0.05" length="0.33" />
      </geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1" />
    <child link="link2" />
    <origin xyz="0 0 0.25" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-1.91986" upper="1.91986" effort="150" velocity="3.0" />
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0" />
      <mass value="1.5" />
      <inertia ixx="0.00201" iyy="0.00201" izz="0.00152" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="3.14159265359 0 0" />
      <geometry>
        <cylinder radius="0.045" length="0.1" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="3.14159265359 0 0" />
      <geometry>
        <cylinder radius="0.045" length="0.1" />
      </geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2" />
    <child link="link3" />
    <origin xyz="0 0 0.35" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-2.61799" upper="2.61799" effort="80" velocity="3.0" />
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.125" rpy="0 0 0" />
      <mass value="1.5" />
      <inertia ixx="0.00841" iyy="0.00841" izz="0.0012" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.135" rpy="3.14159265359 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.23" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.135" rpy="3.14159265359 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.23" />
      </geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3" />
    <child link="link4" />
    <origin xyz="0 0 0.1" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-3.14159" upper="3.14159" effort="30" velocity="3.0" />
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.035" rpy="0 0 0" />
      <mass value="0.8" />
      <inertia ixx="0.00057" iyy="0.00057" izz="0.00049" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.0175" rpy="3.14159265359 0 0" />
      <geometry>
        <cylinder radius="0.035" length="0.035" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.0175" rpy="3.14159265359 0 0" />
      <geometry>
        <cylinder radius="0.035" length="0.035" />
      </geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4" />
    <child link="link5" />
    <origin xyz="0 0 0.25" rpy="0 0 0" />
    <axis xyz="0 1 0" />
    <limit lower="-2.18166" upper="2.18166" effort="30" velocity="3.0" />
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0" />
      <mass value="0.3" />
      <inertia ixx="0.00013" iyy="0.00013" izz="0.000135" ixy="0" ixz="0" iyz="0" />
    </inertial>
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.03" length="0.05" />
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.03" length="0.05" />
      </geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5" />
    <child link="link6" />
    <origin xyz="0 0 0.07" rpy="0 0 0" />
    <axis xyz="0 0 1" />
    <limit lower="-6.28319" upper="6.28319" effort="15" velocity="3.0" />
  </joint>
  <link name="flange" />
  <joint name="flange_joint" type="fixed">
    <parent link="link6" />
    <child link="flange" />
    <origin xyz="0 0 0.05" rpy="0 0 0" />
  </joint>
</robot>
