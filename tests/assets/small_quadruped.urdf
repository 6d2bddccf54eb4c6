<?xml version="1.0"?>
<!-- A small Unitree-style quadruped (legs FL, FR, RL, RR in the file) for the importer tests. -->
<robot name="small_quadruped">
  <link name="base_link">
    <inertial><origin xyz="0 0 0"/><mass value="6.0"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/></inertial>
    <collision><geometry><box size="0.38 0.1 0.11"/></geometry></collision>
  </link>
  <link name="FL_hip">
    <inertial><origin xyz="0 0 0"/><mass value="0.7"/><inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <link name="FL_thigh">
    <inertial><origin xyz="0 0 -0.1"/><mass value="1.0"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.0003"/></inertial>
    <collision><origin xyz="0 0 -0.09"/><geometry><box size="0.03 0.025 0.17"/></geometry></collision>
  </link>
  <link name="FL_calf">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.15"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.00005"/></inertial>
    <collision><origin xyz="0 0 -0.09"/><geometry><box size="0.016 0.016 0.15"/></geometry></collision>
  </link>
  <link name="FL_foot">
    <inertial><origin xyz="0 0 0"/><mass value="0.06"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/></inertial>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <link name="FR_hip">
    <inertial><origin xyz="0 0 0"/><mass value="0.7"/><inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <link name="FR_thigh">
    <inertial><origin xyz="0 0 -0.1"/><mass value="1.0"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.0003"/></inertial>
    <collision><origin xyz="0 0 -0.09"/><geometry><box size="0.03 0.025 0.17"/></geometry></collision>
  </link>
  <link name="FR_calf">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.15"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.00005"/></inertial>
    <collision><origin xyz="0 0 -0.09"/><geometry><box size="0.016 0.016 0.15"/></geometry></collision>
  </link>
  <link name="FR_foot">
    <inertial><origin xyz="0 0 0"/><mass value="0.06"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/></inertial>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <link name="RL_hip">
    <inertial><origin xyz="0 0 0"/><mass value="0.7"/><inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <link name="RL_thigh">
    <inertial><origin xyz="0 0 -0.1"/><mass value="1.0"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.0003"/></inertial>
    <collision><origin xyz="0 0 -0.09"/><geometry><box size="0.03 0.025 0.17"/></geometry></collision>
  </link>
  <link name="RL_calf">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.15"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.00005"/></inertial>
    <collision><origin xyz="0 0 -0.09"/><geometry><box size="0.016 0.016 0.15"/></geometry></collision>
  </link>
  <link name="RL_foot">
    <inertial><origin xyz="0 0 0"/><mass value="0.06"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/></inertial>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <link name="RR_hip">
    <inertial><origin xyz="0 0 0"/><mass value="0.7"/><inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0005"/></inertial>
  </link>
  <link name="RR_thigh">
    <inertial><origin xyz="0 0 -0.1"/><mass value="1.0"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.0003"/></inertial>
    <collision><origin xyz="0 0 -0.09"/><geometry><box size="0.03 0.025 0.17"/></geometry></collision>
  </link>
  <link name="RR_calf">
    <inertial><origin xyz="0 0 -0.1"/><mass value="0.15"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.00005"/></inertial>
    <collision><origin xyz="0 0 -0.09"/><geometry><box size="0.016 0.016 0.15"/></geometry></collision>
  </link>
  <link name="RR_foot">
    <inertial><origin xyz="0 0 0"/><mass value="0.06"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/></inertial>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <joint name="FL_hip_joint" type="revolute">
    <parent link="base_link"/><child link="FL_hip"/><origin xyz="0.19 0.047 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.86" upper="0.86" effort="23.7" velocity="30"/>
  </joint>
  <joint name="FL_thigh_joint" type="revolute">
    <parent link="FL_hip"/><child link="FL_thigh"/><origin xyz="0 0.08 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.69" upper="4.5" effort="23.7" velocity="30"/>
  </joint>
  <joint name="FL_calf_joint" type="revolute">
    <parent link="FL_thigh"/><child link="FL_calf"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2.8" upper="-0.9" effort="35.5" velocity="20"/>
  </joint>
  <joint name="FL_foot_fixed" type="fixed">
    <parent link="FL_calf"/><child link="FL_foot"/><origin xyz="0 0 -0.2"/>
  </joint>
  <joint name="FR_hip_joint" type="revolute">
    <parent link="base_link"/><child link="FR_hip"/><origin xyz="0.19 -0.047 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.86" upper="0.86" effort="23.7" velocity="30"/>
  </joint>
  <joint name="FR_thigh_joint" type="revolute">
    <parent link="FR_hip"/><child link="FR_thigh"/><origin xyz="0 -0.08 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.69" upper="4.5" effort="23.7" velocity="30"/>
  </joint>
  <joint name="FR_calf_joint" type="revolute">
    <parent link="FR_thigh"/><child link="FR_calf"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2.8" upper="-0.9" effort="35.5" velocity="20"/>
  </joint>
  <joint name="FR_foot_fixed" type="fixed">
    <parent link="FR_calf"/><child link="FR_foot"/><origin xyz="0 0 -0.2"/>
  </joint>
  <joint name="RL_hip_joint" type="revolute">
    <parent link="base_link"/><child link="RL_hip"/><origin xyz="-0.19 0.047 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.86" upper="0.86" effort="23.7" velocity="30"/>
  </joint>
  <joint name="RL_thigh_joint" type="revolute">
    <parent link="RL_hip"/><child link="RL_thigh"/><origin xyz="0 0.08 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.69" upper="4.5" effort="23.7" velocity="30"/>
  </joint>
  <joint name="RL_calf_joint" type="revolute">
    <parent link="RL_thigh"/><child link="RL_calf"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2.8" upper="-0.9" effort="35.5" velocity="20"/>
  </joint>
  <joint name="RL_foot_fixed" type="fixed">
    <parent link="RL_calf"/><child link="RL_foot"/><origin xyz="0 0 -0.2"/>
  </joint>
  <joint name="RR_hip_joint" type="revolute">
    <parent link="base_link"/><child link="RR_hip"/><origin xyz="-0.19 -0.047 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.86" upper="0.86" effort="23.7" velocity="30"/>
  </joint>
  <joint name="RR_thigh_joint" type="revolute">
    <parent link="RR_hip"/><child link="RR_thigh"/><origin xyz="0 -0.08 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.69" upper="4.5" effort="23.7" velocity="30"/>
  </joint>
  <joint name="RR_calf_joint" type="revolute">
    <parent link="RR_thigh"/><child link="RR_calf"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2.8" upper="-0.9" effort="35.5" velocity="20"/>
  </joint>
  <joint name="RR_foot_fixed" type="fixed">
    <parent link="RR_calf"/><child link="RR_foot"/><origin xyz="0 0 -0.2"/>
  </joint>
</robot>
