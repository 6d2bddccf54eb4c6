<!-- An 80 kg industrial quadruped written the old way: angles in degrees, no automatic limits (every limit is
     declared), capsules and motors as the main defaults, geared torque motors listed in no particular order,
     legs RL, FR, RR, FL in the file, knees zeroed bent, feet as toe bodies, a knee tendon, a harness weld that is
     off, a contact pair and contact excludes naming bodies and geoms. Written for the metaloco importer tests. -->
<mujoco model="tq_heavy">
  <compiler angle="degree" autolimits="false" inertiafromgeom="false"/>

  <default>
    <joint limited="true" axis="0 1 0" damping="1.5" armature="0.05"/>
    <geom type="capsule" condim="3" friction="0.7" rgba="0.8 0.6 0.1 1"/>
    <motor ctrllimited="true" ctrlrange="-20 20" gear="10"/>
    <default class="hip">
      <joint axis="1 0 0"/>
      <motor gear="10" ctrlrange="-20 20"/>
    </default>
    <default class="knee">
      <joint damping="2"/>
      <motor gear="16" ctrlrange="-20 20"/>
    </default>
  </default>

  <worldbody>
    <light name="top" pos="0 0 4" dir="0 0 -1" directional="true"/>
    <body name="trunk" pos="0 0 0.65" euler="0 0 0">
      <freejoint name="world_to_trunk"/>
      <inertial pos="0.008 0 0.01" mass="56" diaginertia="0.4 2.0 2.2"/>
      <geom name="trunk_box" type="box" size="0.35 0.14 0.085"/>
      <geom name="bumper" type="capsule" size="0.05 0.13" pos="0.38 0 0" euler="90 0 0"/>
      <site name="harness" pos="0 0 0.1"/>
      <body name="RL_hip" pos="-0.3295 0.072 0">
        <inertial pos="0.009 0.006 0" mass="2.0" diaginertia="0.0032 0.0052 0.0036"/>
        <joint name="RL_hip_joint" range="-48 48" class="hip"/>
        <geom type="cylinder" size="0.06 0.045" pos="0 0.040 0" euler="90 0 0"/>
        <body name="RL_thigh" pos="0 0.120 0">
          <inertial pos="-0.005 -0.020 -0.06" mass="3.0" diaginertia="0.042 0.041 0.0065"/>
          <joint name="RL_thigh_joint" range="-57 200"/>
          <geom fromto="0 0 -0.04 0 0 -0.31" size="0.032"/>
          <body name="RL_calf" pos="0 0 -0.35" euler="0 -40 0">
            <inertial pos="0.004 0 -0.14" mass="0.7" diaginertia="0.0098 0.0097 0.00023"/>
            <joint name="RL_calf_joint" range="-123 -3" class="knee"/>
            <geom fromto="0 0 0 0 0 -0.30" size="0.018"/>
            <body name="RL_toe" pos="0 0 -0.35">
              <inertial pos="0 0 0" mass="0.3" diaginertia="0.0002 0.0002 0.0002"/>
              <geom name="RL_toe" type="sphere" size="0.032" friction="0.9" rgba="0.1 0.1 0.1 1"/>
            </body>
          </body>
        </body>
      </body>
      <body name="FR_hip" pos="0.3295 -0.072 0">
        <inertial pos="-0.009 -0.006 0" mass="2.0" diaginertia="0.0032 0.0052 0.0036"/>
        <joint name="FR_hip_joint" range="-48 48" class="hip"/>
        <geom type="cylinder" size="0.06 0.045" pos="0 -0.040 0" euler="90 0 0"/>
        <body name="FR_thigh" pos="0 -0.120 0">
          <inertial pos="-0.005 0.020 -0.06" mass="3.0" diaginertia="0.042 0.041 0.0065"/>
          <joint name="FR_thigh_joint" range="-57 200"/>
          <geom fromto="0 0 -0.04 0 0 -0.31" size="0.032"/>
          <body name="FR_calf" pos="0 0 -0.35" euler="0 -40 0">
            <inertial pos="0.004 0 -0.14" mass="0.7" diaginertia="0.0098 0.0097 0.00023"/>
            <joint name="FR_calf_joint" range="-123 -3" class="knee"/>
            <geom fromto="0 0 0 0 0 -0.30" size="0.018"/>
            <body name="FR_toe" pos="0 0 -0.35">
              <inertial pos="0 0 0" mass="0.3" diaginertia="0.0002 0.0002 0.0002"/>
              <geom name="FR_toe" type="sphere" size="0.032" friction="0.9" rgba="0.1 0.1 0.1 1"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RR_hip" pos="-0.3295 -0.072 0">
        <inertial pos="0.009 -0.006 0" mass="2.0" diaginertia="0.0032 0.0052 0.0036"/>
        <joint name="RR_hip_joint" range="-48 48" class="hip"/>
        <geom type="cylinder" size="0.06 0.045" pos="0 -0.040 0" euler="90 0 0"/>
        <body name="RR_thigh" pos="0 -0.120 0">
          <inertial pos="-0.005 0.020 -0.06" mass="3.0" diaginertia="0.042 0.041 0.0065"/>
          <joint name="RR_thigh_joint" range="-57 200"/>
          <geom fromto="0 0 -0.04 0 0 -0.31" size="0.032"/>
          <body name="RR_calf" pos="0 0 -0.35" euler="0 -40 0">
            <inertial pos="0.004 0 -0.14" mass="0.7" diaginertia="0.0098 0.0097 0.00023"/>
            <joint name="RR_calf_joint" range="-123 -3" class="knee"/>
            <geom fromto="0 0 0 0 0 -0.30" size="0.018"/>
            <body name="RR_toe" pos="0 0 -0.35">
              <inertial pos="0 0 0" mass="0.3" diaginertia="0.0002 0.0002 0.0002"/>
              <geom name="RR_toe" type="sphere" size="0.032" friction="0.9" rgba="0.1 0.1 0.1 1"/>
            </body>
          </body>
        </body>
      </body>
      <body name="FL_hip" pos="0.3295 0.072 0">
        <inertial pos="-0.009 0.006 0" mass="2.0" diaginertia="0.0032 0.0052 0.0036"/>
        <joint name="FL_hip_joint" range="-48 48" class="hip"/>
        <geom type="cylinder" size="0.06 0.045" pos="0 0.040 0" euler="90 0 0"/>
        <body name="FL_thigh" pos="0 0.120 0">
          <inertial pos="-0.005 -0.020 -0.06" mass="3.0" diaginertia="0.042 0.041 0.0065"/>
          <joint name="FL_thigh_joint" range="-57 200"/>
          <geom fromto="0 0 -0.04 0 0 -0.31" size="0.032"/>
          <body name="FL_calf" pos="0 0 -0.35" euler="0 -40 0">
            <inertial pos="0.004 0 -0.14" mass="0.7" diaginertia="0.0098 0.0097 0.00023"/>
            <joint name="FL_calf_joint" range="-123 -3" class="knee"/>
            <geom fromto="0 0 0 0 0 -0.30" size="0.018"/>
            <body name="FL_toe" pos="0 0 -0.35">
              <inertial pos="0 0 0" mass="0.3" diaginertia="0.0002 0.0002 0.0002"/>
              <geom name="FL_toe" type="sphere" size="0.032" friction="0.9" rgba="0.1 0.1 0.1 1"/>
            </body>
          </body>
        </body>
      </body>
    </body>
    <body name="gantry" pos="0 0 1.6" mocap="false">
      <geom type="box" size="0.05 0.05 0.05" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 0.3"/>
    </body>
  </worldbody>

  <tendon>
    <fixed name="knee_sum" limited="false">
      <joint joint="FR_calf_joint" coef="1"/>
      <joint joint="FL_calf_joint" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <weld name="harness" body1="gantry" body2="trunk" active="false"/>
  </equality>

  <contact>
    <pair geom1="FR_toe" geom2="trunk_box"/>
    <exclude body1="trunk" body2="FR_thigh"/>
    <exclude body1="trunk" body2="FL_thigh"/>
  </contact>

  <actuator>
    <motor name="FL_calf_motor" joint="FL_calf_joint" class="knee"/>
    <motor name="RR_hip_motor" joint="RR_hip_joint" class="hip"/>
    <motor name="FR_thigh_motor" joint="FR_thigh_joint"/>
    <motor name="RL_calf_motor" joint="RL_calf_joint" class="knee"/>
    <motor name="FL_hip_motor" joint="FL_hip_joint" class="hip"/>
    <motor name="RR_thigh_motor" joint="RR_thigh_joint"/>
    <motor name="FR_calf_motor" joint="FR_calf_joint" class="knee"/>
    <motor name="RL_hip_motor" joint="RL_hip_joint" class="hip"/>
    <motor name="FL_thigh_motor" joint="FL_thigh_joint"/>
    <motor name="RR_calf_motor" joint="RR_calf_joint" class="knee"/>
    <motor name="FR_hip_motor" joint="FR_hip_joint" class="hip"/>
    <motor name="RL_thigh_motor" joint="RL_thigh_joint"/>
  </actuator>
</mujoco>
