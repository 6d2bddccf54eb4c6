<?xml version="1.0" encoding="utf-8"?>
<!-- A test robot in the style of ANYbotics' public ANYmal B description (our own numbers). -->
<robot name="tq_anymal_b_style" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="grey"><color rgba="0.6 0.6 0.6 1.0"/></material>
  <link name="base">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_base.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <collision><!-- trunk --><origin rpy="0 0 0" xyz="0 0 0.07"/><geometry><box size="0.52 0.26 0.22"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="-0.002 -0.001 0.045"/><mass value="17.4"/>
      <inertia ixx="0.22" ixy="-0.0012" ixz="-0.0021" iyy="0.63" iyz="-0.0013" izz="0.61"/></inertial>
  </link>
  <link name="base_inertia"/>
  <joint name="base_to_base_inertia" type="fixed"><parent link="base"/><child link="base_inertia"/><origin rpy="0 0 0" xyz="0 0 0"/></joint>
  <!-- LH leg -->
  <link name="LH_HIP">
    <visual><origin rpy="0 0 -3.14159265359" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_hip_l.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <inertial><origin rpy="0 0 0" xyz="-0.0620 -0.0040 -0.0002"/><mass value="1.45"/>
      <inertia ixx="0.0024" ixy="0.0" ixz="0.0" iyy="0.0023" iyz="0.0" izz="0.0020"/></inertial>
  </link>
  <joint name="LH_HAA" type="revolute"><parent link="base"/><child link="LH_HIP"/>
    <origin xyz="-0.2850 0.1120 0.0"/><axis xyz="1 0 0"/>
    <limit command_effort="80" effort="80" lower="-9.42" upper="9.42" velocity="15"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="LH_THIGH">
    <visual><origin rpy="0 0 -3.14159265359" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_thigh_l.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <collision><!-- KFE actuator --><origin rpy="1.57079632679 0 0" xyz="0.0 0.0700 -0.255"/><geometry><cylinder length="0.11" radius="0.055"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0.0040 0.0520 -0.21"/><mass value="1.62"/>
      <inertia ixx="0.012" ixy="0.0" ixz="0.0003" iyy="0.012" iyz="-0.0014" izz="0.0025"/></inertial>
  </link>
  <joint name="LH_HFE" type="revolute"><parent link="LH_HIP"/><child link="LH_THIGH"/>
    <origin xyz="-0.0620 0.0430 0.0"/><axis xyz="0 1 0"/>
    <limit command_effort="80" effort="80" lower="-9.42" upper="9.42" velocity="20"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="LH_SHANK">
    <visual><origin rpy="0 0 -3.14159265359" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_shank_l.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <inertial><origin rpy="0 0 0" xyz="-0.0300 -0.0050 0.001"/><mass value="0.21"/>
      <inertia ixx="0.0002" ixy="0.0" ixz="0.0" iyy="0.00068" iyz="0.0" izz="0.00055"/></inertial>
  </link>
  <joint name="LH_KFE" type="revolute"><parent link="LH_THIGH"/><child link="LH_SHANK"/>
    <origin xyz="0.0 0.1050 -0.255"/><axis xyz="0 1 0"/>
    <limit command_effort="80" effort="80" lower="-9.42" upper="9.42" velocity="20"/><dynamics damping="0.0" friction="0.0"/></joint>
  <joint name="LH_SHANK_TO_ADAPTER" type="fixed"><parent link="LH_SHANK"/><child link="LH_ADAPTER"/>
    <origin rpy="0 0 0" xyz="-0.1000 -0.0200 0.0"/></joint>
  <link name="LH_ADAPTER">
    <visual><origin rpy="0 0 0" xyz="0 0 0.032"/><geometry><mesh filename="../meshes/tq_foot.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <collision><origin rpy="0 0 0" xyz="0 0 -0.16"/><geometry><cylinder length="0.24" radius="0.015"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 0 -0.24"/><mass value="0.14"/>
      <inertia ixx="0.0016" ixy="0.0" ixz="0.0" iyy="0.0016" iyz="0.0" izz="0.00005"/></inertial>
  </link>
  <joint name="LH_ADAPTER_TO_FOOT" type="fixed" dont_collapse="true"><parent link="LH_ADAPTER"/><child link="LH_FOOT"/>
    <origin rpy="0 0 0" xyz="0.0 0.0 -0.32"/></joint>
  <link name="LH_FOOT">
    <collision><origin xyz="0 0 0.023"/><geometry><sphere radius="0.031"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 0 0.023"/><mass value="0.05"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.00001"/></inertial>
  </link>
  <!-- RH leg -->
  <link name="RH_HIP">
    <visual><origin rpy="0 0 -3.14159265359" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_hip_r.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <inertial><origin rpy="0 0 0" xyz="-0.0620 0.0040 -0.0002"/><mass value="1.45"/>
      <inertia ixx="0.0024" ixy="0.0" ixz="0.0" iyy="0.0023" iyz="0.0" izz="0.0020"/></inertial>
  </link>
  <joint name="RH_HAA" type="revolute"><parent link="base"/><child link="RH_HIP"/>
    <origin xyz="-0.2850 -0.1120 0.0"/><axis xyz="1 0 0"/>
    <limit command_effort="80" effort="80" lower="-9.42" upper="9.42" velocity="15"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="RH_THIGH">
    <visual><origin rpy="0 0 -3.14159265359" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_thigh_r.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <collision><!-- KFE actuator --><origin rpy="1.57079632679 0 0" xyz="0.0 -0.0700 -0.255"/><geometry><cylinder length="0.11" radius="0.055"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0.0040 -0.0520 -0.21"/><mass value="1.62"/>
      <inertia ixx="0.012" ixy="0.0" ixz="0.0003" iyy="0.012" iyz="-0.0014" izz="0.0025"/></inertial>
  </link>
  <joint name="RH_HFE" type="revolute"><parent link="RH_HIP"/><child link="RH_THIGH"/>
    <origin xyz="-0.0620 -0.0430 0.0"/><axis xyz="0 1 0"/>
    <limit command_effort="80" effort="80" lower="-9.42" upper="9.42" velocity="20"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="RH_SHANK">
    <visual><origin rpy="0 0 -3.14159265359" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_shank_r.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <inertial><origin rpy="0 0 0" xyz="-0.0300 0.0050 0.001"/><mass value="0.21"/>
      <inertia ixx="0.0002" ixy="0.0" ixz="0.0" iyy="0.00068" iyz="0.0" izz="0.00055"/></inertial>
  </link>
  <joint name="RH_KFE" type="revolute"><parent link="RH_THIGH"/><child link="RH_SHANK"/>
    <origin xyz="0.0 -0.1050 -0.255"/><axis xyz="0 1 0"/>
    <limit command_effort="80" effort="80" lower="-9.42" upper="9.42" velocity="20"/><dynamics damping="0.0" friction="0.0"/></joint>
  <joint name="RH_SHANK_TO_ADAPTER" type="fixed"><parent link="RH_SHANK"/><child link="RH_ADAPTER"/>
    <origin rpy="0 0 0" xyz="-0.1000 0.0200 0.0"/></joint>
  <link name="RH_ADAPTER">
    <visual><origin rpy="0 0 0" xyz="0 0 0.032"/><geometry><mesh filename="../meshes/tq_foot.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <collision><origin rpy="0 0 0" xyz="0 0 -0.16"/><geometry><cylinder length="0.24" radius="0.015"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 0 -0.24"/><mass value="0.14"/>
      <inertia ixx="0.0016" ixy="0.0" ixz="0.0" iyy="0.0016" iyz="0.0" izz="0.00005"/></inertial>
  </link>
  <joint name="RH_ADAPTER_TO_FOOT" type="fixed" dont_collapse="true"><parent link="RH_ADAPTER"/><child link="RH_FOOT"/>
    <origin rpy="0 0 0" xyz="0.0 0.0 -0.32"/></joint>
  <link name="RH_FOOT">
    <collision><origin xyz="0 0 0.023"/><geometry><sphere radius="0.031"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 0 0.023"/><mass value="0.05"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.00001"/></inertial>
  </link>
  <!-- LF leg -->
  <link name="LF_HIP">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_hip_l.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <inertial><origin rpy="0 0 0" xyz="0.0620 -0.0040 -0.0002"/><mass value="1.45"/>
      <inertia ixx="0.0024" ixy="0.0" ixz="0.0" iyy="0.0023" iyz="0.0" izz="0.0020"/></inertial>
  </link>
  <joint name="LF_HAA" type="revolute"><parent link="base"/><child link="LF_HIP"/>
    <origin xyz="0.2850 0.1120 0.0"/><axis xyz="1 0 0"/>
    <limit command_effort="80" effort="80" lower="-9.42" upper="9.42" velocity="15"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="LF_THIGH">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_thigh_l.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <collision><!-- KFE actuator --><origin rpy="1.57079632679 0 0" xyz="0.0 0.0700 -0.255"/><geometry><cylinder length="0.11" radius="0.055"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="-0.0040 0.0520 -0.21"/><mass value="1.62"/>
      <inertia ixx="0.012" ixy="0.0" ixz="0.0003" iyy="0.012" iyz="-0.0014" izz="0.0025"/></inertial>
  </link>
  <joint name="LF_HFE" type="revolute"><parent link="LF_HIP"/><child link="LF_THIGH"/>
    <origin xyz="0.0620 0.0430 0.0"/><axis xyz="0 1 0"/>
    <limit command_effort="80" effort="80" lower="-9.42" upper="9.42" velocity="20"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="LF_SHANK">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_shank_l.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <inertial><origin rpy="0 0 0" xyz="0.0300 -0.0050 0.001"/><mass value="0.21"/>
      <inertia ixx="0.0002" ixy="0.0" ixz="0.0" iyy="0.00068" iyz="0.0" izz="0.00055"/></inertial>
  </link>
  <joint name="LF_KFE" type="revolute"><parent link="LF_THIGH"/><child link="LF_SHANK"/>
    <origin xyz="0.0 0.1050 -0.255"/><axis xyz="0 1 0"/>
    <limit command_effort="80" effort="80" lower="-9.42" upper="9.42" velocity="20"/><dynamics damping="0.0" friction="0.0"/></joint>
  <joint name="LF_SHANK_TO_ADAPTER" type="fixed"><parent link="LF_SHANK"/><child link="LF_ADAPTER"/>
    <origin rpy="0 0 0" xyz="0.1000 -0.0200 0.0"/></joint>
  <link name="LF_ADAPTER">
    <visual><origin rpy="0 0 0" xyz="0 0 0.032"/><geometry><mesh filename="../meshes/tq_foot.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <collision><origin rpy="0 0 0" xyz="0 0 -0.16"/><geometry><cylinder length="0.24" radius="0.015"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 0 -0.24"/><mass value="0.14"/>
      <inertia ixx="0.0016" ixy="0.0" ixz="0.0" iyy="0.0016" iyz="0.0" izz="0.00005"/></inertial>
  </link>
  <joint name="LF_ADAPTER_TO_FOOT" type="fixed" dont_collapse="true"><parent link="LF_ADAPTER"/><child link="LF_FOOT"/>
    <origin rpy="0 0 0" xyz="0.0 0.0 -0.32"/></joint>
  <link name="LF_FOOT">
    <collision><origin xyz="0 0 0.023"/><geometry><sphere radius="0.031"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 0 0.023"/><mass value="0.05"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.00001"/></inertial>
  </link>
  <!-- RF leg -->
  <link name="RF_HIP">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_hip_r.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <inertial><origin rpy="0 0 0" xyz="0.0620 0.0040 -0.0002"/><mass value="1.45"/>
      <inertia ixx="0.0024" ixy="0.0" ixz="0.0" iyy="0.0023" iyz="0.0" izz="0.0020"/></inertial>
  </link>
  <joint name="RF_HAA" type="revolute"><parent link="base"/><child link="RF_HIP"/>
    <origin xyz="0.2850 -0.1120 0.0"/><axis xyz="1 0 0"/>
    <limit command_effort="80" effort="80" lower="-9.42" upper="9.42" velocity="15"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="RF_THIGH">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_thigh_r.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <collision><!-- KFE actuator --><origin rpy="1.57079632679 0 0" xyz="0.0 -0.0700 -0.255"/><geometry><cylinder length="0.11" radius="0.055"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="-0.0040 -0.0520 -0.21"/><mass value="1.62"/>
      <inertia ixx="0.012" ixy="0.0" ixz="0.0003" iyy="0.012" iyz="-0.0014" izz="0.0025"/></inertial>
  </link>
  <joint name="RF_HFE" type="revolute"><parent link="RF_HIP"/><child link="RF_THIGH"/>
    <origin xyz="0.0620 -0.0430 0.0"/><axis xyz="0 1 0"/>
    <limit command_effort="80" effort="80" lower="-9.42" upper="9.42" velocity="20"/><dynamics damping="0.0" friction="0.0"/></joint>
  <link name="RF_SHANK">
    <visual><origin rpy="0 0 0" xyz="0 0 0"/><geometry><mesh filename="../meshes/tq_shank_r.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <inertial><origin rpy="0 0 0" xyz="0.0300 0.0050 0.001"/><mass value="0.21"/>
      <inertia ixx="0.0002" ixy="0.0" ixz="0.0" iyy="0.00068" iyz="0.0" izz="0.00055"/></inertial>
  </link>
  <joint name="RF_KFE" type="revolute"><parent link="RF_THIGH"/><child link="RF_SHANK"/>
    <origin xyz="0.0 -0.1050 -0.255"/><axis xyz="0 1 0"/>
    <limit command_effort="80" effort="80" lower="-9.42" upper="9.42" velocity="20"/><dynamics damping="0.0" friction="0.0"/></joint>
  <joint name="RF_SHANK_TO_ADAPTER" type="fixed"><parent link="RF_SHANK"/><child link="RF_ADAPTER"/>
    <origin rpy="0 0 0" xyz="0.1000 0.0200 0.0"/></joint>
  <link name="RF_ADAPTER">
    <visual><origin rpy="0 0 0" xyz="0 0 0.032"/><geometry><mesh filename="../meshes/tq_foot.dae" scale="0.001 0.001 0.001"/></geometry></visual>
    <collision><origin rpy="0 0 0" xyz="0 0 -0.16"/><geometry><cylinder length="0.24" radius="0.015"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 0 -0.24"/><mass value="0.14"/>
      <inertia ixx="0.0016" ixy="0.0" ixz="0.0" iyy="0.0016" iyz="0.0" izz="0.00005"/></inertial>
  </link>
  <joint name="RF_ADAPTER_TO_FOOT" type="fixed" dont_collapse="true"><parent link="RF_ADAPTER"/><child link="RF_FOOT"/>
    <origin rpy="0 0 0" xyz="0.0 0.0 -0.32"/></joint>
  <link name="RF_FOOT">
    <collision><origin xyz="0 0 0.023"/><geometry><sphere radius="0.031"/></geometry></collision>
    <inertial><origin rpy="0 0 0" xyz="0 0 0.023"/><mass value="0.05"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.00001"/></inertial>
  </link>
</robot>
