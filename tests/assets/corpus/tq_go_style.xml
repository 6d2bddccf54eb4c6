<!-- A 15 kg Unitree-class quadruped in the style of the public MuJoCo model collections: nested default
     classes, soft foot spheres on the calves, calf capsules ending just above the feet, a tracking camera and a
     light aimed at the trunk, position servos listed hips first. Its visual meshes are not shipped: only the
     collision shapes (group 3) remain. Written for the metaloco importer tests. -->
<mujoco model="tq_go_style">
  <compiler angle="radian" autolimits="true"/>

  <option cone="elliptic" impratio="100"/>

  <default>
    <default class="tq">
      <geom friction="0.4" margin="0.001" condim="1"/>
      <joint axis="0 1 0" damping="0.1" armature="0.01" frictionloss="0.2"/>
      <position kp="60" kv="2" forcerange="-23.7 23.7"/>
      <default class="abduction">
        <joint axis="1 0 0" range="-1.05 1.05"/>
        <position ctrlrange="-1.05 1.05"/>
      </default>
      <default class="front_hip">
        <joint range="-1.57 3.49"/>
        <position ctrlrange="-1.57 3.49"/>
      </default>
      <default class="back_hip">
        <joint range="-0.52 4.53"/>
        <position ctrlrange="-0.52 4.53"/>
      </default>
      <default class="knee">
        <joint range="-2.72 -0.84"/>
        <position forcerange="-45.4 45.4" ctrlrange="-2.72 -0.84"/>
      </default>
      <default class="collision">
        <geom group="3"/>
        <default class="hip_left1">
          <geom type="cylinder" size="0.046 0.02" pos="0 0.05 0" quat="1 1 0 0"/>
        </default>
        <default class="hip_left2">
          <geom type="cylinder" size="0.032 0.02" pos="0 0.075 0" quat="1 1 0 0"/>
        </default>
        <default class="hip_left3">
          <geom type="cylinder" size="0.046 0.02" quat="1 1 0 0"/>
        </default>
        <default class="hip_right1">
          <geom type="cylinder" size="0.046 0.02" pos="0 -0.05 0" quat="1 1 0 0"/>
        </default>
        <default class="hip_right2">
          <geom type="cylinder" size="0.032 0.02" pos="0 -0.075 0" quat="1 1 0 0"/>
        </default>
        <default class="hip_right3">
          <geom type="cylinder" size="0.046 0.02" quat="1 1 0 0"/>
        </default>
        <default class="thigh1">
          <geom type="capsule" size="0.016" fromto="-0.02 0 -0.02 -0.02 0 -0.16"/>
        </default>
        <default class="thigh2">
          <geom type="capsule" size="0.014" fromto="-0.02 0 -0.16 0 0 -0.2"/>
        </default>
        <default class="calf1">
          <geom type="capsule" size="0.012" fromto="0 0 0 0.018 0 -0.12"/>
        </default>
        <default class="calf2">
          <geom type="capsule" size="0.011" fromto="0.018 0 -0.12 0 0 -0.2"/>
        </default>
        <default class="foot">
          <geom type="sphere" size="0.022" pos="0 0 -0.213" priority="1" solimp="0.015 1 0.022" condim="6"
            friction="0.8 0.02 0.01"/>
        </default>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="key" mode="targetbodycom" target="trunk" pos="0.5 -1 2.5" cutoff="40"/>
    <body name="trunk" pos="0 0 0.445" childclass="tq">
      <camera name="tracking" mode="trackcom" pos="0 -1 0.8" xyaxes="1 0 0 0 1 1"/>
      <inertial pos="0.0212 0.0021 -0.0052" quat="0.0046 0.7139 0.0046 0.7002" mass="6.921"
        diaginertia="0.1074 0.0981 0.0245"/>
      <freejoint/>
      <geom class="collision" type="box" size="0.188 0.047 0.057"/>
      <geom class="collision" type="capsule" size="0.046 0.14" pos="0 0 -0.01" quat="1 0 1 0"/>
      <geom class="collision" type="box" size="0.03 0.05 0.04" pos="0.26 0 0.01"/>
      <site name="imu" pos="-0.0257 0.0094 0.0114"/>
      <site name="head" pos="0.29 0 0.02" size="0.02" group="5"/>
      <body name="FR_hip" pos="0.1934 -0.0465 0">
        <inertial pos="-0.0054 -0.0018 0" mass="0.678" diaginertia="0.00048 0.00088 0.00059"/>
        <joint name="FR_hip_joint" class="abduction"/>
        <geom class="hip_right1"/>
        <geom class="hip_right2"/>
        <body name="FR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.0037 0.0224 -0.0327" mass="1.152" diaginertia="0.00584 0.0058 0.00103"/>
          <joint name="FR_thigh_joint" class="front_hip"/>
          <geom class="thigh1"/>
          <geom class="thigh2"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <inertial pos="0.0055 0 -0.1153" mass="0.241" diaginertia="0.00145 0.00146 4.3e-05"/>
            <joint name="FR_calf_joint" class="knee"/>
            <geom class="calf1"/>
            <geom class="calf2"/>
            <geom name="FR" class="foot"/>
            <site name="FR" pos="0 0 -0.213" type="sphere" size="0.022" group="5"/>
          </body>
        </body>
      </body>
      <body name="FL_hip" pos="0.1934 0.0465 0">
        <inertial pos="-0.0054 0.0018 0" mass="0.678" diaginertia="0.00048 0.00088 0.00059"/>
        <joint name="FL_hip_joint" class="abduction"/>
        <geom class="hip_left1"/>
        <geom class="hip_left2"/>
        <body name="FL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.0037 -0.0224 -0.0327" mass="1.152" diaginertia="0.00584 0.0058 0.00103"/>
          <joint name="FL_thigh_joint" class="front_hip"/>
          <geom class="thigh1"/>
          <geom class="thigh2"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <inertial pos="0.0055 0 -0.1153" mass="0.241" diaginertia="0.00145 0.00146 4.3e-05"/>
            <joint name="FL_calf_joint" class="knee"/>
            <geom class="calf1"/>
            <geom class="calf2"/>
            <geom name="FL" class="foot"/>
            <site name="FL" pos="0 0 -0.213" type="sphere" size="0.022" group="5"/>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.1934 -0.0465 0">
        <inertial pos="0.0054 -0.0018 0" mass="0.678" diaginertia="0.00048 0.00088 0.00059"/>
        <joint name="RR_hip_joint" class="abduction"/>
        <geom class="hip_right1"/>
        <geom class="hip_right2"/>
        <geom class="hip_right3"/>
        <body name="RR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.0037 0.0224 -0.0327" mass="1.152" diaginertia="0.00584 0.0058 0.00103"/>
          <joint name="RR_thigh_joint" class="back_hip"/>
          <geom class="thigh1"/>
          <geom class="thigh2"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <inertial pos="0.0055 0 -0.1153" mass="0.241" diaginertia="0.00145 0.00146 4.3e-05"/>
            <joint name="RR_calf_joint" class="knee"/>
            <geom class="calf1"/>
            <geom class="calf2"/>
            <geom name="RR" class="foot"/>
            <site name="RR" pos="0 0 -0.213" type="sphere" size="0.022" group="5"/>
          </body>
        </body>
      </body>
      <body name="RL_hip" pos="-0.1934 0.0465 0">
        <inertial pos="0.0054 0.0018 0" mass="0.678" diaginertia="0.00048 0.00088 0.00059"/>
        <joint name="RL_hip_joint" class="abduction"/>
        <geom class="hip_left1"/>
        <geom class="hip_left2"/>
        <geom class="hip_left3"/>
        <body name="RL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.0037 -0.0224 -0.0327" mass="1.152" diaginertia="0.00584 0.0058 0.00103"/>
          <joint name="RL_thigh_joint" class="back_hip"/>
          <geom class="thigh1"/>
          <geom class="thigh2"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <inertial pos="0.0055 0 -0.1153" mass="0.241" diaginertia="0.00145 0.00146 4.3e-05"/>
            <joint name="RL_calf_joint" class="knee"/>
            <geom class="calf1"/>
            <geom class="calf2"/>
            <geom name="RL" class="foot"/>
            <site name="RL" pos="0 0 -0.213" type="sphere" size="0.022" group="5"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position class="abduction" name="FL_hip" joint="FL_hip_joint"/>
    <position class="abduction" name="FR_hip" joint="FR_hip_joint"/>
    <position class="abduction" name="RL_hip" joint="RL_hip_joint"/>
    <position class="abduction" name="RR_hip" joint="RR_hip_joint"/>
    <position class="front_hip" name="FL_thigh" joint="FL_thigh_joint"/>
    <position class="front_hip" name="FR_thigh" joint="FR_thigh_joint"/>
    <position class="back_hip" name="RL_thigh" joint="RL_thigh_joint"/>
    <position class="back_hip" name="RR_thigh" joint="RR_thigh_joint"/>
    <position class="knee" name="FL_calf" joint="FL_calf_joint"/>
    <position class="knee" name="FR_calf" joint="FR_calf_joint"/>
    <position class="knee" name="RL_calf" joint="RL_calf_joint"/>
    <position class="knee" name="RR_calf" joint="RR_calf_joint"/>
  </actuator>

  <sensor>
    <jointpos name="FR_hip_pos" joint="FR_hip_joint"/>
    <jointpos name="FR_thigh_pos" joint="FR_thigh_joint"/>
    <jointpos name="FR_calf_pos" joint="FR_calf_joint"/>
    <jointpos name="FL_hip_pos" joint="FL_hip_joint"/>
    <jointpos name="FL_thigh_pos" joint="FL_thigh_joint"/>
    <jointpos name="FL_calf_pos" joint="FL_calf_joint"/>
    <jointpos name="RR_hip_pos" joint="RR_hip_joint"/>
    <jointpos name="RR_thigh_pos" joint="RR_thigh_joint"/>
    <jointpos name="RR_calf_pos" joint="RR_calf_joint"/>
    <jointpos name="RL_hip_pos" joint="RL_hip_joint"/>
    <jointpos name="RL_thigh_pos" joint="RL_thigh_joint"/>
    <jointpos name="RL_calf_pos" joint="RL_calf_joint"/>
    <framequat name="orientation" objtype="site" objname="imu"/>
    <gyro name="gyro" site="imu"/>
  </sensor>

  <keyframe>
    <key name="home" qpos="0 0 0.27 1 0 0 0 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8 0 0.9 -1.8"
      ctrl="0 0 0 0 0.9 0.9 0.9 0.9 -1.8 -1.8 -1.8 -1.8"/>
  </keyframe>
</mujoco>
