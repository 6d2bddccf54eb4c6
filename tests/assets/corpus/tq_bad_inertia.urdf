<?xml version="1.0" encoding="utf-8"?>
<!-- A 45 kg quadruped in the naming of a Swiss research robot (LF/RF/LH/RH, HAA/HFE/KFE), knees all pointing
     backward, right abduction axes negated, feet as collision spheres at the end of the shank links (no foot
     link), and thigh inertias exported wrongly (ixx + iyy < izz), which MuJoCo refuses unless told to
     balance them. Written for the metaloco importer tests. -->
<robot name="tq_bad_inertia">
  <link name="base">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.01"/>
      <mass value="27.0"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="1.1"/>
    </inertial>
    <collision>
      <geometry><box size="0.56 0.24 0.16"/></geometry>
    </collision>
  </link>
  <joint name="LF_HAA" type="revolute">
    <parent link="base"/>
    <child link="LF_HIP"/>
    <origin xyz="0.277 0.116 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" velocity="7.5" lower="-0.72" upper="0.72"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="LF_HIP">
    <inertial>
      <origin rpy="0 0 0" xyz="0.05 -0.01 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0025" ixy="0" ixz="0" iyy="0.0048" iyz="0" izz="0.0041"/>
    </inertial>
    <collision>
      <origin xyz="0.06 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="LF_HFE" type="revolute">
    <parent link="LF_HIP"/>
    <child link="LF_THIGH"/>
    <origin xyz="0.06 0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" velocity="7.5" lower="-1.6" upper="2.6"/>
  </joint>
  <link name="LF_THIGH">
    <!-- inertia from an old CAD export: ixx + iyy < izz -->
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.02 -0.12"/>
      <mass value="2.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.03"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><box size="0.05 0.04 0.22"/></geometry>
    </collision>
  </link>
  <joint name="LF_KFE" type="revolute">
    <parent link="LF_THIGH"/>
    <child link="LF_SHANK"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="110" velocity="7.5" lower="-2.6" upper="-0.4"/>
  </joint>
  <link name="LF_SHANK">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.15"/>
      <mass value="0.45"/>
      <inertia ixx="0.0036" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="6e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.22"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="RF_HAA" type="revolute">
    <parent link="base"/>
    <child link="RF_HIP"/>
    <origin xyz="0.277 -0.116 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit effort="80" velocity="7.5" lower="-0.72" upper="0.72"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RF_HIP">
    <inertial>
      <origin rpy="0 0 0" xyz="0.05 0.01 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0025" ixy="0" ixz="0" iyy="0.0048" iyz="0" izz="0.0041"/>
    </inertial>
    <collision>
      <origin xyz="0.06 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="RF_HFE" type="revolute">
    <parent link="RF_HIP"/>
    <child link="RF_THIGH"/>
    <origin xyz="0.06 -0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" velocity="7.5" lower="-1.6" upper="2.6"/>
  </joint>
  <link name="RF_THIGH">
    <!-- inertia from an old CAD export: ixx + iyy < izz -->
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.02 -0.12"/>
      <mass value="2.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.03"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><box size="0.05 0.04 0.22"/></geometry>
    </collision>
  </link>
  <joint name="RF_KFE" type="revolute">
    <parent link="RF_THIGH"/>
    <child link="RF_SHANK"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="110" velocity="7.5" lower="-2.6" upper="-0.4"/>
  </joint>
  <link name="RF_SHANK">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.15"/>
      <mass value="0.45"/>
      <inertia ixx="0.0036" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="6e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.22"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="LH_HAA" type="revolute">
    <parent link="base"/>
    <child link="LH_HIP"/>
    <origin xyz="-0.277 0.116 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="80" velocity="7.5" lower="-0.72" upper="0.72"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="LH_HIP">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.05 -0.01 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0025" ixy="0" ixz="0" iyy="0.0048" iyz="0" izz="0.0041"/>
    </inertial>
    <collision>
      <origin xyz="-0.06 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="LH_HFE" type="revolute">
    <parent link="LH_HIP"/>
    <child link="LH_THIGH"/>
    <origin xyz="-0.06 0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" velocity="7.5" lower="-1.6" upper="2.6"/>
  </joint>
  <link name="LH_THIGH">
    <!-- inertia from an old CAD export: ixx + iyy < izz -->
    <inertial>
      <origin rpy="0 0 0" xyz="0 0.02 -0.12"/>
      <mass value="2.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.03"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><box size="0.05 0.04 0.22"/></geometry>
    </collision>
  </link>
  <joint name="LH_KFE" type="revolute">
    <parent link="LH_THIGH"/>
    <child link="LH_SHANK"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="110" velocity="7.5" lower="-2.6" upper="-0.4"/>
  </joint>
  <link name="LH_SHANK">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.15"/>
      <mass value="0.45"/>
      <inertia ixx="0.0036" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="6e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.22"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="RH_HAA" type="revolute">
    <parent link="base"/>
    <child link="RH_HIP"/>
    <origin xyz="-0.277 -0.116 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit effort="80" velocity="7.5" lower="-0.72" upper="0.72"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RH_HIP">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.05 0.01 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0025" ixy="0" ixz="0" iyy="0.0048" iyz="0" izz="0.0041"/>
    </inertial>
    <collision>
      <origin xyz="-0.06 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>
  <joint name="RH_HFE" type="revolute">
    <parent link="RH_HIP"/>
    <child link="RH_THIGH"/>
    <origin xyz="-0.06 -0.08 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="80" velocity="7.5" lower="-1.6" upper="2.6"/>
  </joint>
  <link name="RH_THIGH">
    <!-- inertia from an old CAD export: ixx + iyy < izz -->
    <inertial>
      <origin rpy="0 0 0" xyz="0 -0.02 -0.12"/>
      <mass value="2.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.03"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><box size="0.05 0.04 0.22"/></geometry>
    </collision>
  </link>
  <joint name="RH_KFE" type="revolute">
    <parent link="RH_THIGH"/>
    <child link="RH_SHANK"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="110" velocity="7.5" lower="-2.6" upper="-0.4"/>
  </joint>
  <link name="RH_SHANK">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 -0.15"/>
      <mass value="0.45"/>
      <inertia ixx="0.0036" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="6e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.22"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.3" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
</robot>
