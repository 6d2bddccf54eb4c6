<?xml version="1.0" encoding="utf-8"?>
<!-- A 29 kg quadruped as a test-rig URDF from a research repository: the base is welded to a "world" link at
     0.6 m (a fixed base), feet are fixed-joint links with spheres, inertias carry products of inertia, the
     legs come FL, FR, RL, RR. Written for the metaloco importer tests: importing it frees the base. -->
<robot name="tq_fixed_base">
  <link name="world"/>
  <joint name="world_to_base" type="fixed">
    <parent link="world"/>
    <child link="base"/>
    <origin rpy="0 0 0" xyz="0 0 0.6"/>
  </joint>
  <link name="base">
    <collision>
      <geometry><box size="0.647 0.15 0.112"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.008 0.0008 0.0003"/>
      <mass value="12.0"/>
      <inertia ixx="0.058" ixy="0.0001" ixz="0.0015" iyy="0.38" iyz="1e-05" izz="0.41"/>
    </inertial>
  </link>
  <link name="FL_hip">
    <collision>
      <origin rpy="1.5708 0 0" xyz="0 0.083 0"/>
      <geometry><cylinder length="0.0418" radius="0.046"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0206 0.0162 0"/>
      <mass value="1.9"/>
      <inertia ixx="0.0022" ixy="-0.00012" ixz="0" iyy="0.0039" iyz="0" izz="0.0025"/>
    </inertial>
  </link>
  <joint name="FL_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0.2399 0.051 0"/>
    <parent link="base"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="44" lower="-1.2217" upper="1.2217" velocity="20"/>
  </joint>
  <link name="FL_thigh">
    <collision>
      <origin rpy="0 1.5708 0" xyz="0 0 -0.125"/>
      <geometry><box size="0.25 0.0374 0.043"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0097 -0.0266 -0.0317"/>
      <mass value="1.9"/>
      <inertia ixx="0.0107" ixy="0" ixz="0.00055" iyy="0.0106" iyz="0" izz="0.0023"/>
    </inertial>
  </link>
  <joint name="FL_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0.083 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit effort="44" lower="-1.57" upper="3.49" velocity="20"/>
  </joint>
  <link name="FL_calf">
    <collision>
      <origin rpy="0 1.5708 0" xyz="0 0 -0.1"/>
      <geometry><box size="0.19 0.0208 0.016"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0027 0 -0.142"/>
      <mass value="0.35"/>
      <inertia ixx="0.0033" ixy="0" ixz="0" iyy="0.0033" iyz="0" izz="5e-05"/>
    </inertial>
  </link>
  <joint name="FL_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.25"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <limit effort="55" lower="-2.775" upper="-0.646" velocity="16"/>
  </joint>
  <link name="FL_foot">
    <collision>
      <geometry><sphere radius="0.0265"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.6e-05" ixy="0" ixz="0" iyy="1.6e-05" iyz="0" izz="1.6e-05"/>
    </inertial>
  </link>
  <joint name="FL_foot_fixed" type="fixed" dont_collapse="true">
    <origin rpy="0 0 0" xyz="0 0 -0.25"/>
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
  </joint>
  <link name="FR_hip">
    <collision>
      <origin rpy="1.5708 0 0" xyz="0 -0.083 0"/>
      <geometry><cylinder length="0.0418" radius="0.046"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0206 -0.0162 0"/>
      <mass value="1.9"/>
      <inertia ixx="0.0022" ixy="0.00012" ixz="0" iyy="0.0039" iyz="0" izz="0.0025"/>
    </inertial>
  </link>
  <joint name="FR_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0.2399 -0.051 0"/>
    <parent link="base"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="44" lower="-1.2217" upper="1.2217" velocity="20"/>
  </joint>
  <link name="FR_thigh">
    <collision>
      <origin rpy="0 1.5708 0" xyz="0 0 -0.125"/>
      <geometry><box size="0.25 0.0374 0.043"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0097 0.0266 -0.0317"/>
      <mass value="1.9"/>
      <inertia ixx="0.0107" ixy="0" ixz="0.00055" iyy="0.0106" iyz="0" izz="0.0023"/>
    </inertial>
  </link>
  <joint name="FR_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 -0.083 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit effort="44" lower="-1.57" upper="3.49" velocity="20"/>
  </joint>
  <link name="FR_calf">
    <collision>
      <origin rpy="0 1.5708 0" xyz="0 0 -0.1"/>
      <geometry><box size="0.19 0.0208 0.016"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0027 0 -0.142"/>
      <mass value="0.35"/>
      <inertia ixx="0.0033" ixy="0" ixz="0" iyy="0.0033" iyz="0" izz="5e-05"/>
    </inertial>
  </link>
  <joint name="FR_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.25"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <limit effort="55" lower="-2.775" upper="-0.646" velocity="16"/>
  </joint>
  <link name="FR_foot">
    <collision>
      <geometry><sphere radius="0.0265"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.6e-05" ixy="0" ixz="0" iyy="1.6e-05" iyz="0" izz="1.6e-05"/>
    </inertial>
  </link>
  <joint name="FR_foot_fixed" type="fixed" dont_collapse="true">
    <origin rpy="0 0 0" xyz="0 0 -0.25"/>
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
  </joint>
  <link name="RL_hip">
    <collision>
      <origin rpy="1.5708 0 0" xyz="0 0.083 0"/>
      <geometry><cylinder length="0.0418" radius="0.046"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0206 0.0162 0"/>
      <mass value="1.9"/>
      <inertia ixx="0.0022" ixy="0.00012" ixz="0" iyy="0.0039" iyz="0" izz="0.0025"/>
    </inertial>
  </link>
  <joint name="RL_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="-0.2399 0.051 0"/>
    <parent link="base"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="44" lower="-1.2217" upper="1.2217" velocity="20"/>
  </joint>
  <link name="RL_thigh">
    <collision>
      <origin rpy="0 1.5708 0" xyz="0 0 -0.125"/>
      <geometry><box size="0.25 0.0374 0.043"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0097 -0.0266 -0.0317"/>
      <mass value="1.9"/>
      <inertia ixx="0.0107" ixy="0" ixz="0.00055" iyy="0.0106" iyz="0" izz="0.0023"/>
    </inertial>
  </link>
  <joint name="RL_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0.083 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit effort="44" lower="-1.57" upper="3.49" velocity="20"/>
  </joint>
  <link name="RL_calf">
    <collision>
      <origin rpy="0 1.5708 0" xyz="0 0 -0.1"/>
      <geometry><box size="0.19 0.0208 0.016"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0027 0 -0.142"/>
      <mass value="0.35"/>
      <inertia ixx="0.0033" ixy="0" ixz="0" iyy="0.0033" iyz="0" izz="5e-05"/>
    </inertial>
  </link>
  <joint name="RL_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.25"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <limit effort="55" lower="-2.775" upper="-0.646" velocity="16"/>
  </joint>
  <link name="RL_foot">
    <collision>
      <geometry><sphere radius="0.0265"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.6e-05" ixy="0" ixz="0" iyy="1.6e-05" iyz="0" izz="1.6e-05"/>
    </inertial>
  </link>
  <joint name="RL_foot_fixed" type="fixed" dont_collapse="true">
    <origin rpy="0 0 0" xyz="0 0 -0.25"/>
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
  </joint>
  <link name="RR_hip">
    <collision>
      <origin rpy="1.5708 0 0" xyz="0 -0.083 0"/>
      <geometry><cylinder length="0.0418" radius="0.046"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0206 -0.0162 0"/>
      <mass value="1.9"/>
      <inertia ixx="0.0022" ixy="-0.00012" ixz="0" iyy="0.0039" iyz="0" izz="0.0025"/>
    </inertial>
  </link>
  <joint name="RR_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="-0.2399 -0.051 0"/>
    <parent link="base"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0" friction="0"/>
    <limit effort="44" lower="-1.2217" upper="1.2217" velocity="20"/>
  </joint>
  <link name="RR_thigh">
    <collision>
      <origin rpy="0 1.5708 0" xyz="0 0 -0.125"/>
      <geometry><box size="0.25 0.0374 0.043"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0097 0.0266 -0.0317"/>
      <mass value="1.9"/>
      <inertia ixx="0.0107" ixy="0" ixz="0.00055" iyy="0.0106" iyz="0" izz="0.0023"/>
    </inertial>
  </link>
  <joint name="RR_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 -0.083 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit effort="44" lower="-1.57" upper="3.49" velocity="20"/>
  </joint>
  <link name="RR_calf">
    <collision>
      <origin rpy="0 1.5708 0" xyz="0 0 -0.1"/>
      <geometry><box size="0.19 0.0208 0.016"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0027 0 -0.142"/>
      <mass value="0.35"/>
      <inertia ixx="0.0033" ixy="0" ixz="0" iyy="0.0033" iyz="0" izz="5e-05"/>
    </inertial>
  </link>
  <joint name="RR_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.25"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <limit effort="55" lower="-2.775" upper="-0.646" velocity="16"/>
  </joint>
  <link name="RR_foot">
    <collision>
      <geometry><sphere radius="0.0265"/></geometry>
    </collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.6e-05" ixy="0" ixz="0" iyy="1.6e-05" iyz="0" izz="1.6e-05"/>
    </inertial>
  </link>
  <joint name="RR_foot_fixed" type="fixed" dont_collapse="true">
    <origin rpy="0 0 0" xyz="0 0 -0.25"/>
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
  </joint>
</robot>
