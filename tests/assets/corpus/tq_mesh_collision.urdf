<?xml version="1.0" ?>
<!-- A 60 kg quadruped whose every collision shape is a mesh (the files are not shipped, as happens when a
     description is copied without its package), feet included: it imports only with primitive shapes
     (--primitives-only). Written for the metaloco importer tests. -->
<robot name="tq_mesh_collision">
  <link name="trunk">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/trunk.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/trunk_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0087 0.0019 0.0003"/>
      <mass value="40.0"/>
      <inertia ixx="0.19" ixy="0.0005" ixz="0.009" iyy="1.06" iyz="0.0001" izz="1.15"/>
    </inertial>
  </link>
  <joint name="FR_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0.3455 -0.072 0"/>
    <parent link="trunk"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0.01" friction="0.2"/>
    <limit effort="140" lower="-0.75" upper="0.75" velocity="19.7"/>
  </joint>
  <link name="FR_hip">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/hip.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/hip_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0099 -0.0022 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.0022" ixy="0" ixz="0" iyy="0.0046" iyz="0" izz="0.0033"/>
    </inertial>
  </link>
  <joint name="FR_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 -0.12675 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0.2"/>
    <limit effort="140" lower="-1.0" upper="3.5" velocity="19.7"/>
  </joint>
  <link name="FR_thigh">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/thigh.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/thigh_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0049 0.0329 -0.0483"/>
      <mass value="2.6"/>
      <inertia ixx="0.0325" ixy="0" ixz="0" iyy="0.0312" iyz="0" izz="0.0047"/>
    </inertial>
  </link>
  <joint name="FR_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.35"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0.2"/>
    <limit effort="280" lower="-2.6" upper="-0.6" velocity="15.6"/>
  </joint>
  <link name="FR_calf">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/calf.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/calf_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0046 0 -0.141"/>
      <mass value="0.7"/>
      <inertia ixx="0.0096" ixy="0" ixz="0" iyy="0.0097" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="FR_foot_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 -0.35"/>
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
  </joint>
  <link name="FR_foot">
    <collision><geometry><mesh filename="package://tq_big_description/meshes/foot_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="3e-05"/>
    </inertial>
  </link>
  <joint name="FL_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0.3455 0.072 0"/>
    <parent link="trunk"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0.01" friction="0.2"/>
    <limit effort="140" lower="-0.75" upper="0.75" velocity="19.7"/>
  </joint>
  <link name="FL_hip">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/hip.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/hip_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0099 0.0022 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.0022" ixy="0" ixz="0" iyy="0.0046" iyz="0" izz="0.0033"/>
    </inertial>
  </link>
  <joint name="FL_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0.12675 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0.2"/>
    <limit effort="140" lower="-1.0" upper="3.5" velocity="19.7"/>
  </joint>
  <link name="FL_thigh">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/thigh.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/thigh_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0049 -0.0329 -0.0483"/>
      <mass value="2.6"/>
      <inertia ixx="0.0325" ixy="0" ixz="0" iyy="0.0312" iyz="0" izz="0.0047"/>
    </inertial>
  </link>
  <joint name="FL_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.35"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0.2"/>
    <limit effort="280" lower="-2.6" upper="-0.6" velocity="15.6"/>
  </joint>
  <link name="FL_calf">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/calf.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/calf_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0046 0 -0.141"/>
      <mass value="0.7"/>
      <inertia ixx="0.0096" ixy="0" ixz="0" iyy="0.0097" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="FL_foot_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 -0.35"/>
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
  </joint>
  <link name="FL_foot">
    <collision><geometry><mesh filename="package://tq_big_description/meshes/foot_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="3e-05"/>
    </inertial>
  </link>
  <joint name="RR_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="-0.3455 -0.072 0"/>
    <parent link="trunk"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0.01" friction="0.2"/>
    <limit effort="140" lower="-0.75" upper="0.75" velocity="19.7"/>
  </joint>
  <link name="RR_hip">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/hip.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/hip_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0099 -0.0022 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.0022" ixy="0" ixz="0" iyy="0.0046" iyz="0" izz="0.0033"/>
    </inertial>
  </link>
  <joint name="RR_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 -0.12675 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0.2"/>
    <limit effort="140" lower="-1.0" upper="3.5" velocity="19.7"/>
  </joint>
  <link name="RR_thigh">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/thigh.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/thigh_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0049 0.0329 -0.0483"/>
      <mass value="2.6"/>
      <inertia ixx="0.0325" ixy="0" ixz="0" iyy="0.0312" iyz="0" izz="0.0047"/>
    </inertial>
  </link>
  <joint name="RR_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.35"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0.2"/>
    <limit effort="280" lower="-2.6" upper="-0.6" velocity="15.6"/>
  </joint>
  <link name="RR_calf">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/calf.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/calf_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0046 0 -0.141"/>
      <mass value="0.7"/>
      <inertia ixx="0.0096" ixy="0" ixz="0" iyy="0.0097" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="RR_foot_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 -0.35"/>
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
  </joint>
  <link name="RR_foot">
    <collision><geometry><mesh filename="package://tq_big_description/meshes/foot_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="3e-05"/>
    </inertial>
  </link>
  <joint name="RL_hip_joint" type="revolute">
    <origin rpy="0 0 0" xyz="-0.3455 0.072 0"/>
    <parent link="trunk"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <dynamics damping="0.01" friction="0.2"/>
    <limit effort="140" lower="-0.75" upper="0.75" velocity="19.7"/>
  </joint>
  <link name="RL_hip">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/hip.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/hip_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0099 0.0022 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.0022" ixy="0" ixz="0" iyy="0.0046" iyz="0" izz="0.0033"/>
    </inertial>
  </link>
  <joint name="RL_thigh_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0.12675 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0.2"/>
    <limit effort="140" lower="-1.0" upper="3.5" velocity="19.7"/>
  </joint>
  <link name="RL_thigh">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/thigh.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/thigh_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="-0.0049 -0.0329 -0.0483"/>
      <mass value="2.6"/>
      <inertia ixx="0.0325" ixy="0" ixz="0" iyy="0.0312" iyz="0" izz="0.0047"/>
    </inertial>
  </link>
  <joint name="RL_calf_joint" type="revolute">
    <origin rpy="0 0 0" xyz="0 0 -0.35"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.01" friction="0.2"/>
    <limit effort="280" lower="-2.6" upper="-0.6" velocity="15.6"/>
  </joint>
  <link name="RL_calf">
    <visual><geometry><mesh filename="package://tq_big_description/meshes/calf.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://tq_big_description/meshes/calf_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0.0046 0 -0.141"/>
      <mass value="0.7"/>
      <inertia ixx="0.0096" ixy="0" ixz="0" iyy="0.0097" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="RL_foot_fixed" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 -0.35"/>
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
  </joint>
  <link name="RL_foot">
    <collision><geometry><mesh filename="package://tq_big_description/meshes/foot_collision.stl"/></geometry></collision>
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="3e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="3e-05"/>
    </inertial>
  </link>
</robot>
