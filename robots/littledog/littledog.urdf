<?xml version="1.0"?>
<!-- Generated from robots/littledog/description.py by `python -m robots.generate`;
     do not edit by hand. -->
<robot name="littledog">
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.001625" ixy="0" ixz="0" iyy="0.009178" iyz="0" izz="0.008794"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.24 0.08 0.05"/></geometry>
      <material name="body_material"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.24 0.08 0.05"/></geometry>
    </collision>
  </link>

  <joint name="front_left_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="front_left_hip"/>
    <origin xyz="0.101 0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="2.5" velocity="10"/>
  </joint>

  <link name="front_left_hip">
    <inertial>
      <origin xyz="0 0.0029 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0118 0" rpy="1.57079633 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0236"/></geometry>
      <material name="front_left_hip_material"><color rgba="0.2 0.2 0.2 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0.0118 0" rpy="1.57079633 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0236"/></geometry>
    </collision>
  </link>

  <joint name="front_left_hip_pitch" type="revolute">
    <parent link="front_left_hip"/>
    <child link="front_left_upper_leg"/>
    <origin xyz="0 0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.5" upper="2.4" effort="2.5" velocity="10"/>
  </joint>

  <link name="front_left_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.0166" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="8.2e-05" ixy="0" ixz="0" iyy="8.9e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159265 0"/>
      <geometry><cylinder radius="0.009" length="0.0631"/></geometry>
      <material name="front_left_upper_leg_material"><color rgba="0.25 0.25 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159265 0"/>
      <geometry><cylinder radius="0.009" length="0.0631"/></geometry>
    </collision>
  </link>

  <joint name="front_left_knee" type="revolute">
    <parent link="front_left_upper_leg"/>
    <child link="front_left_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="1" effort="2.5" velocity="10"/>
  </joint>

  <link name="front_left_lower_leg">
    <inertial>
      <origin xyz="0 0 -0.0202" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="3.8e-05" ixy="0" ixz="0" iyy="3.5e-05" iyz="0" izz="4e-06"/>
    </inertial>
    <visual>
      <origin xyz="-0.0112625 0 -0.0418625" rpy="0 2.87877997 3.14159265"/>
      <geometry><cylinder radius="0.006" length="0.0867020833"/></geometry>
      <material name="front_left_lower_leg_material"><color rgba="0.3 0.3 0.35 1"/></material>
    </visual>
    <collision>
      <origin xyz="-0.0112625 0 -0.0418625" rpy="0 2.87877997 3.14159265"/>
      <geometry><cylinder radius="0.006" length="0.0867020833"/></geometry>
    </collision>
  </link>

  <joint name="LF_foot_fixed" type="fixed">
    <parent link="front_left_lower_leg"/>
    <child link="LF_foot"/>
    <origin xyz="-0.0265 0 -0.0985" rpy="0 0 0"/>
  </joint>
  <link name="LF_foot">
    <visual>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="LF_foot_material"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <joint name="front_right_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="front_right_hip"/>
    <origin xyz="0.101 -0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="2.5" velocity="10"/>
  </joint>

  <link name="front_right_hip">
    <inertial>
      <origin xyz="0 -0.0029 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.0118 0" rpy="1.57079633 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0236"/></geometry>
      <material name="front_right_hip_material"><color rgba="0.2 0.2 0.2 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 -0.0118 0" rpy="1.57079633 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0236"/></geometry>
    </collision>
  </link>

  <joint name="front_right_hip_pitch" type="revolute">
    <parent link="front_right_hip"/>
    <child link="front_right_upper_leg"/>
    <origin xyz="0 -0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.5" upper="2.4" effort="2.5" velocity="10"/>
  </joint>

  <link name="front_right_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.0166" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="8.2e-05" ixy="0" ixz="0" iyy="8.9e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159265 0"/>
      <geometry><cylinder radius="0.009" length="0.0631"/></geometry>
      <material name="front_right_upper_leg_material"><color rgba="0.25 0.25 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159265 0"/>
      <geometry><cylinder radius="0.009" length="0.0631"/></geometry>
    </collision>
  </link>

  <joint name="front_right_knee" type="revolute">
    <parent link="front_right_upper_leg"/>
    <child link="front_right_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="1" effort="2.5" velocity="10"/>
  </joint>

  <link name="front_right_lower_leg">
    <inertial>
      <origin xyz="0 0 -0.0202" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="3.8e-05" ixy="0" ixz="0" iyy="3.5e-05" iyz="0" izz="4e-06"/>
    </inertial>
    <visual>
      <origin xyz="-0.0112625 0 -0.0418625" rpy="0 2.87877997 3.14159265"/>
      <geometry><cylinder radius="0.006" length="0.0867020833"/></geometry>
      <material name="front_right_lower_leg_material"><color rgba="0.3 0.3 0.35 1"/></material>
    </visual>
    <collision>
      <origin xyz="-0.0112625 0 -0.0418625" rpy="0 2.87877997 3.14159265"/>
      <geometry><cylinder radius="0.006" length="0.0867020833"/></geometry>
    </collision>
  </link>

  <joint name="RF_foot_fixed" type="fixed">
    <parent link="front_right_lower_leg"/>
    <child link="RF_foot"/>
    <origin xyz="-0.0265 0 -0.0985" rpy="0 0 0"/>
  </joint>
  <link name="RF_foot">
    <visual>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="RF_foot_material"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <joint name="back_left_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="back_left_hip"/>
    <origin xyz="-0.101 0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="2.5" velocity="10"/>
  </joint>

  <link name="back_left_hip">
    <inertial>
      <origin xyz="0 0.0029 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0118 0" rpy="1.57079633 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0236"/></geometry>
      <material name="back_left_hip_material"><color rgba="0.2 0.2 0.2 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0.0118 0" rpy="1.57079633 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0236"/></geometry>
    </collision>
  </link>

  <joint name="back_left_hip_pitch" type="revolute">
    <parent link="back_left_hip"/>
    <child link="back_left_upper_leg"/>
    <origin xyz="0 0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="3.5" effort="2.5" velocity="10"/>
  </joint>

  <link name="back_left_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.0166" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="8.2e-05" ixy="0" ixz="0" iyy="8.9e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159265 0"/>
      <geometry><cylinder radius="0.009" length="0.0631"/></geometry>
      <material name="back_left_upper_leg_material"><color rgba="0.25 0.25 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159265 0"/>
      <geometry><cylinder radius="0.009" length="0.0631"/></geometry>
    </collision>
  </link>

  <joint name="back_left_knee" type="revolute">
    <parent link="back_left_upper_leg"/>
    <child link="back_left_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="3.1" effort="2.5" velocity="10"/>
  </joint>

  <link name="back_left_lower_leg">
    <inertial>
      <origin xyz="0 0 -0.0202" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="3.8e-05" ixy="0" ixz="0" iyy="3.5e-05" iyz="0" izz="4e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0112625 0 -0.0418625" rpy="0 2.87877997 0"/>
      <geometry><cylinder radius="0.006" length="0.0867020833"/></geometry>
      <material name="back_left_lower_leg_material"><color rgba="0.3 0.3 0.35 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0112625 0 -0.0418625" rpy="0 2.87877997 0"/>
      <geometry><cylinder radius="0.006" length="0.0867020833"/></geometry>
    </collision>
  </link>

  <joint name="LH_foot_fixed" type="fixed">
    <parent link="back_left_lower_leg"/>
    <child link="LH_foot"/>
    <origin xyz="0.0265 0 -0.0985" rpy="0 0 0"/>
  </joint>
  <link name="LH_foot">
    <visual>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="LH_foot_material"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

  <joint name="back_right_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="back_right_hip"/>
    <origin xyz="-0.101 -0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="2.5" velocity="10"/>
  </joint>

  <link name="back_right_hip">
    <inertial>
      <origin xyz="0 -0.0029 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.0118 0" rpy="1.57079633 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0236"/></geometry>
      <material name="back_right_hip_material"><color rgba="0.2 0.2 0.2 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 -0.0118 0" rpy="1.57079633 0 0"/>
      <geometry><cylinder radius="0.012" length="0.0236"/></geometry>
    </collision>
  </link>

  <joint name="back_right_hip_pitch" type="revolute">
    <parent link="back_right_hip"/>
    <child link="back_right_upper_leg"/>
    <origin xyz="0 -0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="3.5" effort="2.5" velocity="10"/>
  </joint>

  <link name="back_right_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.0166" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="8.2e-05" ixy="0" ixz="0" iyy="8.9e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159265 0"/>
      <geometry><cylinder radius="0.009" length="0.0631"/></geometry>
      <material name="back_right_upper_leg_material"><color rgba="0.25 0.25 0.3 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159265 0"/>
      <geometry><cylinder radius="0.009" length="0.0631"/></geometry>
    </collision>
  </link>

  <joint name="back_right_knee" type="revolute">
    <parent link="back_right_upper_leg"/>
    <child link="back_right_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="3.1" effort="2.5" velocity="10"/>
  </joint>

  <link name="back_right_lower_leg">
    <inertial>
      <origin xyz="0 0 -0.0202" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="3.8e-05" ixy="0" ixz="0" iyy="3.5e-05" iyz="0" izz="4e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0112625 0 -0.0418625" rpy="0 2.87877997 0"/>
      <geometry><cylinder radius="0.006" length="0.0867020833"/></geometry>
      <material name="back_right_lower_leg_material"><color rgba="0.3 0.3 0.35 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0112625 0 -0.0418625" rpy="0 2.87877997 0"/>
      <geometry><cylinder radius="0.006" length="0.0867020833"/></geometry>
    </collision>
  </link>

  <joint name="RH_foot_fixed" type="fixed">
    <parent link="back_right_lower_leg"/>
    <child link="RH_foot"/>
    <origin xyz="0.0265 0 -0.0985" rpy="0 0 0"/>
  </joint>
  <link name="RH_foot">
    <visual>
      <geometry><sphere radius="0.01"/></geometry>
      <material name="RH_foot_material"><color rgba="0.1 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>

</robot>
