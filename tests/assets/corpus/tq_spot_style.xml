<!-- A 33 kg quadruped in the style of the public MuJoCo model of a large commercial robot: collision only
     through meshes (convex hulls; the visual meshes are not shipped), a stiff contact default, foot spheres on
     the lower legs, contact excludes between the body and the upper legs, position servos that inherit the
     joint ranges and joint-side torque limits, legs fl, fr, hl, hr. Written for the metaloco importer tests. -->
<mujoco model="tq_spot_style">
  <compiler angle="radian" meshdir="meshes"/>

  <option integrator="implicitfast" cone="elliptic" impratio="100"/>

  <visual>
    <global ellipsoidinertia="true"/>
  </visual>

  <asset>
    <mesh file="tq_body_collision.obj"/>
    <mesh file="tq_upper_leg_collision.obj"/>
    <mesh file="tq_lower_leg_collision.obj"/>
  </asset>

  <default>
    <default class="spot">
      <geom solref="0.004 1"/>
      <joint actuatorfrcrange="-45 45" damping="0.5"/>
      <position kp="300" kv="20" inheritrange="1"/>
      <default class="knee">
        <joint actuatorfrcrange="-115 115"/>
      </default>
      <default class="collision">
        <geom group="3" type="mesh"/>
        <default class="foot">
          <geom type="sphere" size="0.036" pos="0 0 -0.3365" priority="1" condim="6" solimp="0.015 1 0.036"
            friction="0.8 0.02 0.01"/>
        </default>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="body" childclass="spot" pos="0 0 0.75">
      <freejoint name="freejoint"/>
      <inertial pos="0.0064 0 0.0009" mass="17.5" diaginertia="0.12 0.42 0.48"/>
      <geom mesh="tq_body_collision" class="collision"/>
      <body name="fl_hip" pos="0.29785 0.055 0">
        <inertial pos="-0.0054 0.0128 0" quat="1 1 -1 1" mass="1.5" diaginertia="0.0022 0.0021 0.0018"/>
        <joint name="fl_hx" axis="1 0 0" range="-0.785398 0.785398"/>
        <body name="fl_uleg" pos="0 0.1108 0">
          <inertial pos="0.0051 -0.0024 -0.121" mass="2.1" diaginertia="0.0262 0.0260 0.0027"/>
          <joint name="fl_hy" axis="0 1 0" range="-0.898845 2.29511"/>
          <geom mesh="tq_upper_leg_collision" class="collision"/>
          <body name="fl_lleg" pos="0.025 0 -0.32">
            <inertial pos="0.0023 0 -0.18" quat="1 0 0 1" mass="0.35" diaginertia="0.0041 0.0040 0.00015"/>
            <joint name="fl_kn" class="knee" axis="0 1 0" range="-2.7929 -0.254402"/>
            <geom mesh="tq_lower_leg_collision" class="collision"/>
            <geom name="FL" class="foot"/>
          </body>
        </body>
      </body>
      <body name="fr_hip" pos="0.29785 -0.055 0">
        <inertial pos="-0.0054 -0.0128 0" quat="1 1 -1 1" mass="1.5" diaginertia="0.0022 0.0021 0.0018"/>
        <joint name="fr_hx" axis="1 0 0" range="-0.785398 0.785398"/>
        <body name="fr_uleg" pos="0 -0.1108 0">
          <inertial pos="0.0051 0.0024 -0.121" mass="2.1" diaginertia="0.0262 0.0260 0.0027"/>
          <joint name="fr_hy" axis="0 1 0" range="-0.898845 2.29511"/>
          <geom mesh="tq_upper_leg_collision" class="collision"/>
          <body name="fr_lleg" pos="0.025 0 -0.32">
            <inertial pos="0.0023 0 -0.18" quat="1 0 0 1" mass="0.35" diaginertia="0.0041 0.0040 0.00015"/>
            <joint name="fr_kn" class="knee" axis="0 1 0" range="-2.7929 -0.254402"/>
            <geom mesh="tq_lower_leg_collision" class="collision"/>
            <geom name="FR" class="foot"/>
          </body>
        </body>
      </body>
      <body name="hl_hip" pos="-0.29785 0.055 0">
        <inertial pos="0.0054 0.0128 0" quat="1 1 -1 1" mass="1.5" diaginertia="0.0022 0.0021 0.0018"/>
        <joint name="hl_hx" axis="1 0 0" range="-0.785398 0.785398"/>
        <body name="hl_uleg" pos="0 0.1108 0">
          <inertial pos="0.0051 -0.0024 -0.121" mass="2.1" diaginertia="0.0262 0.0260 0.0027"/>
          <joint name="hl_hy" axis="0 1 0" range="-0.898845 2.29511"/>
          <geom mesh="tq_upper_leg_collision" class="collision"/>
          <body name="hl_lleg" pos="0.025 0 -0.32">
            <inertial pos="0.0023 0 -0.18" quat="1 0 0 1" mass="0.35" diaginertia="0.0041 0.0040 0.00015"/>
            <joint name="hl_kn" class="knee" axis="0 1 0" range="-2.7929 -0.254402"/>
            <geom mesh="tq_lower_leg_collision" class="collision"/>
            <geom name="HL" class="foot"/>
          </body>
        </body>
      </body>
      <body name="hr_hip" pos="-0.29785 -0.055 0">
        <inertial pos="0.0054 -0.0128 0" quat="1 1 -1 1" mass="1.5" diaginertia="0.0022 0.0021 0.0018"/>
        <joint name="hr_hx" axis="1 0 0" range="-0.785398 0.785398"/>
        <body name="hr_uleg" pos="0 -0.1108 0">
          <inertial pos="0.0051 0.0024 -0.121" mass="2.1" diaginertia="0.0262 0.0260 0.0027"/>
          <joint name="hr_hy" axis="0 1 0" range="-0.898845 2.29511"/>
          <geom mesh="tq_upper_leg_collision" class="collision"/>
          <body name="hr_lleg" pos="0.025 0 -0.32">
            <inertial pos="0.0023 0 -0.18" quat="1 0 0 1" mass="0.35" diaginertia="0.0041 0.0040 0.00015"/>
            <joint name="hr_kn" class="knee" axis="0 1 0" range="-2.7929 -0.254402"/>
            <geom mesh="tq_lower_leg_collision" class="collision"/>
            <geom name="HR" class="foot"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="body" body2="fl_uleg"/>
    <exclude body1="body" body2="fr_uleg"/>
    <exclude body1="body" body2="hl_uleg"/>
    <exclude body1="body" body2="hr_uleg"/>
  </contact>

  <actuator>
    <position class="spot" name="fl_hx" joint="fl_hx"/>
    <position class="spot" name="fl_hy" joint="fl_hy"/>
    <position class="knee" name="fl_kn" joint="fl_kn"/>
    <position class="spot" name="fr_hx" joint="fr_hx"/>
    <position class="spot" name="fr_hy" joint="fr_hy"/>
    <position class="knee" name="fr_kn" joint="fr_kn"/>
    <position class="spot" name="hl_hx" joint="hl_hx"/>
    <position class="spot" name="hl_hy" joint="hl_hy"/>
    <position class="knee" name="hl_kn" joint="hl_kn"/>
    <position class="spot" name="hr_hx" joint="hr_hx"/>
    <position class="spot" name="hr_hy" joint="hr_hy"/>
    <position class="knee" name="hr_kn" joint="hr_kn"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.46 1 0 0 0 0 1.04 -1.8 0 1.04 -1.8 0 1.04 -1.8 0 1.04 -1.8"
      ctrl="0 1.04 -1.8 0 1.04 -1.8 0 1.04 -1.8 0 1.04 -1.8"/>
  </keyframe>
</mujoco>
