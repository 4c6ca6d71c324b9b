<?xml version="1.0"?>
<!-- Generated from robots/hexapod/description.py by `python -m robots.generate`;
     do not edit by hand. -->
<robot name="hexapod">
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.78"/>
      <inertia ixx="0.002312375" ixy="0" ixz="0" iyy="0.002312375" iyz="0" izz="0.00429975"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.105" length="0.05"/></geometry>
      <material name="body_material"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.105" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="l1_coxa" type="revolute">
    <parent link="body"/>
    <child link="l1_coxa_link"/>
    <origin xyz="0.0736121593 0.0425 0" rpy="0 0 0.523598776"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="0.9" velocity="5"/>
  </joint>

  <link name="l1_coxa_link">
    <inertial>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="1.125e-05" ixy="0" ixz="0" iyy="1.125e-05" iyz="0" izz="1.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
      <material name="l1_coxa_link_material"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
    </collision>
  </link>

  <joint name="l1_femur" type="revolute">
    <parent link="l1_coxa_link"/>
    <child link="l1_femur_link"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="0.9" velocity="5"/>
  </joint>

  <link name="l1_femur_link">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.085"/>
      <inertia ixx="8.33e-06" ixy="0" ixz="0" iyy="1.78783333e-05" iyz="0" izz="1.78783333e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.03 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.014" length="0.044"/></geometry>
      <material name="l1_femur_link_material"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.014" length="0.044"/></geometry>
    </collision>
  </link>

  <joint name="l1_tibia" type="revolute">
    <parent link="l1_femur_link"/>
    <child link="l1_tibia_link"/>
    <origin xyz="0.06 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="2.6" effort="0.9" velocity="5"/>
  </joint>

  <link name="l1_tibia_link">
    <inertial>
      <origin xyz="0.059 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="5.4e-07" ixy="0" ixz="0" iyy="2.836e-05" iyz="0" izz="2.836e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.059 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.006" length="0.106"/></geometry>
      <material name="l1_tibia_link_material"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.059 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.006" length="0.106"/></geometry>
    </collision>
  </link>

  <joint name="L1_foot_fixed" type="fixed">
    <parent link="l1_tibia_link"/>
    <child link="L1_foot"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
  </joint>
  <link name="L1_foot">
    <visual>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="L1_foot_material"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <joint name="r1_coxa" type="revolute">
    <parent link="body"/>
    <child link="r1_coxa_link"/>
    <origin xyz="0.0736121593 -0.0425 0" rpy="0 0 -0.523598776"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="0.9" velocity="5"/>
  </joint>

  <link name="r1_coxa_link">
    <inertial>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="1.125e-05" ixy="0" ixz="0" iyy="1.125e-05" iyz="0" izz="1.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
      <material name="r1_coxa_link_material"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
    </collision>
  </link>

  <joint name="r1_femur" type="revolute">
    <parent link="r1_coxa_link"/>
    <child link="r1_femur_link"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="0.9" velocity="5"/>
  </joint>

  <link name="r1_femur_link">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.085"/>
      <inertia ixx="8.33e-06" ixy="0" ixz="0" iyy="1.78783333e-05" iyz="0" izz="1.78783333e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.03 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.014" length="0.044"/></geometry>
      <material name="r1_femur_link_material"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.014" length="0.044"/></geometry>
    </collision>
  </link>

  <joint name="r1_tibia" type="revolute">
    <parent link="r1_femur_link"/>
    <child link="r1_tibia_link"/>
    <origin xyz="0.06 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="2.6" effort="0.9" velocity="5"/>
  </joint>

  <link name="r1_tibia_link">
    <inertial>
      <origin xyz="0.059 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="5.4e-07" ixy="0" ixz="0" iyy="2.836e-05" iyz="0" izz="2.836e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.059 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.006" length="0.106"/></geometry>
      <material name="r1_tibia_link_material"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.059 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.006" length="0.106"/></geometry>
    </collision>
  </link>

  <joint name="R1_foot_fixed" type="fixed">
    <parent link="r1_tibia_link"/>
    <child link="R1_foot"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
  </joint>
  <link name="R1_foot">
    <visual>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="R1_foot_material"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <joint name="l2_coxa" type="revolute">
    <parent link="body"/>
    <child link="l2_coxa_link"/>
    <origin xyz="0 0.085 0" rpy="0 0 1.57079633"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="0.9" velocity="5"/>
  </joint>

  <link name="l2_coxa_link">
    <inertial>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="1.125e-05" ixy="0" ixz="0" iyy="1.125e-05" iyz="0" izz="1.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
      <material name="l2_coxa_link_material"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
    </collision>
  </link>

  <joint name="l2_femur" type="revolute">
    <parent link="l2_coxa_link"/>
    <child link="l2_femur_link"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="0.9" velocity="5"/>
  </joint>

  <link name="l2_femur_link">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.085"/>
      <inertia ixx="8.33e-06" ixy="0" ixz="0" iyy="1.78783333e-05" iyz="0" izz="1.78783333e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.03 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.014" length="0.044"/></geometry>
      <material name="l2_femur_link_material"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.014" length="0.044"/></geometry>
    </collision>
  </link>

  <joint name="l2_tibia" type="revolute">
    <parent link="l2_femur_link"/>
    <child link="l2_tibia_link"/>
    <origin xyz="0.06 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="2.6" effort="0.9" velocity="5"/>
  </joint>

  <link name="l2_tibia_link">
    <inertial>
      <origin xyz="0.059 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="5.4e-07" ixy="0" ixz="0" iyy="2.836e-05" iyz="0" izz="2.836e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.059 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.006" length="0.106"/></geometry>
      <material name="l2_tibia_link_material"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.059 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.006" length="0.106"/></geometry>
    </collision>
  </link>

  <joint name="L2_foot_fixed" type="fixed">
    <parent link="l2_tibia_link"/>
    <child link="L2_foot"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
  </joint>
  <link name="L2_foot">
    <visual>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="L2_foot_material"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <joint name="r2_coxa" type="revolute">
    <parent link="body"/>
    <child link="r2_coxa_link"/>
    <origin xyz="0 -0.085 0" rpy="0 0 -1.57079633"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="0.9" velocity="5"/>
  </joint>

  <link name="r2_coxa_link">
    <inertial>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="1.125e-05" ixy="0" ixz="0" iyy="1.125e-05" iyz="0" izz="1.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
      <material name="r2_coxa_link_material"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
    </collision>
  </link>

  <joint name="r2_femur" type="revolute">
    <parent link="r2_coxa_link"/>
    <child link="r2_femur_link"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="0.9" velocity="5"/>
  </joint>

  <link name="r2_femur_link">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.085"/>
      <inertia ixx="8.33e-06" ixy="0" ixz="0" iyy="1.78783333e-05" iyz="0" izz="1.78783333e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.03 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.014" length="0.044"/></geometry>
      <material name="r2_femur_link_material"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.014" length="0.044"/></geometry>
    </collision>
  </link>

  <joint name="r2_tibia" type="revolute">
    <parent link="r2_femur_link"/>
    <child link="r2_tibia_link"/>
    <origin xyz="0.06 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="2.6" effort="0.9" velocity="5"/>
  </joint>

  <link name="r2_tibia_link">
    <inertial>
      <origin xyz="0.059 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="5.4e-07" ixy="0" ixz="0" iyy="2.836e-05" iyz="0" izz="2.836e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.059 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.006" length="0.106"/></geometry>
      <material name="r2_tibia_link_material"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.059 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.006" length="0.106"/></geometry>
    </collision>
  </link>

  <joint name="R2_foot_fixed" type="fixed">
    <parent link="r2_tibia_link"/>
    <child link="R2_foot"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
  </joint>
  <link name="R2_foot">
    <visual>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="R2_foot_material"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <joint name="l3_coxa" type="revolute">
    <parent link="body"/>
    <child link="l3_coxa_link"/>
    <origin xyz="-0.0736121593 0.0425 0" rpy="0 0 2.61799388"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="0.9" velocity="5"/>
  </joint>

  <link name="l3_coxa_link">
    <inertial>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="1.125e-05" ixy="0" ixz="0" iyy="1.125e-05" iyz="0" izz="1.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
      <material name="l3_coxa_link_material"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
    </collision>
  </link>

  <joint name="l3_femur" type="revolute">
    <parent link="l3_coxa_link"/>
    <child link="l3_femur_link"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="0.9" velocity="5"/>
  </joint>

  <link name="l3_femur_link">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.085"/>
      <inertia ixx="8.33e-06" ixy="0" ixz="0" iyy="1.78783333e-05" iyz="0" izz="1.78783333e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.03 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.014" length="0.044"/></geometry>
      <material name="l3_femur_link_material"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.014" length="0.044"/></geometry>
    </collision>
  </link>

  <joint name="l3_tibia" type="revolute">
    <parent link="l3_femur_link"/>
    <child link="l3_tibia_link"/>
    <origin xyz="0.06 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="2.6" effort="0.9" velocity="5"/>
  </joint>

  <link name="l3_tibia_link">
    <inertial>
      <origin xyz="0.059 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="5.4e-07" ixy="0" ixz="0" iyy="2.836e-05" iyz="0" izz="2.836e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.059 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.006" length="0.106"/></geometry>
      <material name="l3_tibia_link_material"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.059 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.006" length="0.106"/></geometry>
    </collision>
  </link>

  <joint name="L3_foot_fixed" type="fixed">
    <parent link="l3_tibia_link"/>
    <child link="L3_foot"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
  </joint>
  <link name="L3_foot">
    <visual>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="L3_foot_material"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <joint name="r3_coxa" type="revolute">
    <parent link="body"/>
    <child link="r3_coxa_link"/>
    <origin xyz="-0.0736121593 -0.0425 0" rpy="0 0 -2.61799388"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="0.9" velocity="5"/>
  </joint>

  <link name="r3_coxa_link">
    <inertial>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <mass value="0.075"/>
      <inertia ixx="1.125e-05" ixy="0" ixz="0" iyy="1.125e-05" iyz="0" izz="1.125e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
      <material name="r3_coxa_link_material"><color rgba="0.15 0.15 0.15 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.015 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.03"/></geometry>
    </collision>
  </link>

  <joint name="r3_femur" type="revolute">
    <parent link="r3_coxa_link"/>
    <child link="r3_femur_link"/>
    <origin xyz="0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="0.9" velocity="5"/>
  </joint>

  <link name="r3_femur_link">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.085"/>
      <inertia ixx="8.33e-06" ixy="0" ixz="0" iyy="1.78783333e-05" iyz="0" izz="1.78783333e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.03 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.014" length="0.044"/></geometry>
      <material name="r3_femur_link_material"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.014" length="0.044"/></geometry>
    </collision>
  </link>

  <joint name="r3_tibia" type="revolute">
    <parent link="r3_femur_link"/>
    <child link="r3_tibia_link"/>
    <origin xyz="0.06 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="2.6" effort="0.9" velocity="5"/>
  </joint>

  <link name="r3_tibia_link">
    <inertial>
      <origin xyz="0.059 0 0" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="5.4e-07" ixy="0" ixz="0" iyy="2.836e-05" iyz="0" izz="2.836e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.059 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.006" length="0.106"/></geometry>
      <material name="r3_tibia_link_material"><color rgba="0.75 0.75 0.8 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.059 0 0" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.006" length="0.106"/></geometry>
    </collision>
  </link>

  <joint name="R3_foot_fixed" type="fixed">
    <parent link="r3_tibia_link"/>
    <child link="R3_foot"/>
    <origin xyz="0.12 0 0" rpy="0 0 0"/>
  </joint>
  <link name="R3_foot">
    <visual>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="R3_foot_material"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

</robot>
