<!-- A 50 kg quadruped in the pattern of a well-known Swiss research robot: front knees bend backward, hind
     knees forward (the knees face each other), LF/RF/LH/RH legs with HAA/HFE/KFE joints. The template needs
     every knee pointing backward, so the importer must refuse it with that reason. Written for the metaloco
     importer tests. -->
<mujoco model="tq_knees_inward">
  <compiler angle="radian" autolimits="true"/>

  <option cone="elliptic" impratio="100"/>

  <default>
    <default class="anymal">
      <joint damping="1" frictionloss="0.1"/>
      <default class="collision">
        <geom group="3" type="cylinder"/>
        <default class="foot">
          <geom type="sphere" size="0.03" priority="1" solimp="0.015 1 0.031" condim="6" friction="0.8 0.02 0.01"/>
        </default>
      </default>
      <default class="affine">
        <position kp="100" ctrlrange="-6.28 6.28" forcerange="-80 80"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="spotlight" mode="targetbodycom" target="base" pos="0 -1 2" cutoff="30"/>
    <body name="base" pos="0 0 0.62" childclass="anymal">
      <freejoint/>
      <inertial mass="24" pos="0 0 0.05" quat="0.5 0.5 0.5 0.5" diaginertia="0.64 0.62 0.22"/>
      <geom class="collision" size="0.29 0.07 0.09" type="box"/>
      <body name="LF_HIP" pos="0.300 0.104 0">
        <inertial mass="2.8" pos="0.050 -0.015 -0.008" diaginertia="0.0059 0.0049 0.0033"/>
        <joint name="LF_HAA" axis="1 0 0" range="-0.72 0.49"/>
        <geom class="collision" size="0.05 0.07" pos="0.060 0 0" quat="1 0 1 0"/>
        <body name="LF_THIGH" pos="0.060 0.070 0">
          <inertial mass="3.1" pos="0.03 0 -0.14" diaginertia="0.030 0.030 0.0042"/>
          <joint name="LF_HFE" axis="0 1 0" range="-1.6 1.6"/>
          <geom class="collision" size="0.0375 0.03 0.14" pos="0 0 -0.14" type="box"/>
          <body name="LF_SHANK" pos="0 0 -0.285">
            <inertial mass="0.6" pos="0 0 -0.12" diaginertia="0.010 0.009 0.0011"/>
            <joint name="LF_KFE" axis="0 1 0" range="-2.6 -0.3"/>
            <geom class="collision" size="0.0175 0.12" pos="0 0 -0.15"/>
            <geom class="foot" pos="0 0 -0.31"/>
          </body>
        </body>
      </body>
      <body name="RF_HIP" pos="0.300 -0.104 0">
        <inertial mass="2.8" pos="0.050 0.015 -0.008" diaginertia="0.0059 0.0049 0.0033"/>
        <joint name="RF_HAA" axis="1 0 0" range="-0.72 0.49"/>
        <geom class="collision" size="0.05 0.07" pos="0.060 0 0" quat="1 0 1 0"/>
        <body name="RF_THIGH" pos="0.060 -0.070 0">
          <inertial mass="3.1" pos="0.03 0 -0.14" diaginertia="0.030 0.030 0.0042"/>
          <joint name="RF_HFE" axis="0 1 0" range="-1.6 1.6"/>
          <geom class="collision" size="0.0375 0.03 0.14" pos="0 0 -0.14" type="box"/>
          <body name="RF_SHANK" pos="0 0 -0.285">
            <inertial mass="0.6" pos="0 0 -0.12" diaginertia="0.010 0.009 0.0011"/>
            <joint name="RF_KFE" axis="0 1 0" range="-2.6 -0.3"/>
            <geom class="collision" size="0.0175 0.12" pos="0 0 -0.15"/>
            <geom class="foot" pos="0 0 -0.31"/>
          </body>
        </body>
      </body>
      <body name="LH_HIP" pos="-0.300 0.104 0">
        <inertial mass="2.8" pos="-0.050 -0.015 -0.008" diaginertia="0.0059 0.0049 0.0033"/>
        <joint name="LH_HAA" axis="1 0 0" range="-0.72 0.49"/>
        <geom class="collision" size="0.05 0.07" pos="-0.060 0 0" quat="1 0 1 0"/>
        <body name="LH_THIGH" pos="-0.060 0.070 0">
          <inertial mass="3.1" pos="0.03 0 -0.14" diaginertia="0.030 0.030 0.0042"/>
          <joint name="LH_HFE" axis="0 1 0" range="-1.6 1.6"/>
          <geom class="collision" size="0.0375 0.03 0.14" pos="0 0 -0.14" type="box"/>
          <body name="LH_SHANK" pos="0 0 -0.285">
            <inertial mass="0.6" pos="0 0 -0.12" diaginertia="0.010 0.009 0.0011"/>
            <joint name="LH_KFE" axis="0 1 0" range="0.3 2.6"/>
            <geom class="collision" size="0.0175 0.12" pos="0 0 -0.15"/>
            <geom class="foot" pos="0 0 -0.31"/>
          </body>
        </body>
      </body>
      <body name="RH_HIP" pos="-0.300 -0.104 0">
        <inertial mass="2.8" pos="-0.050 0.015 -0.008" diaginertia="0.0059 0.0049 0.0033"/>
        <joint name="RH_HAA" axis="1 0 0" range="-0.72 0.49"/>
        <geom class="collision" size="0.05 0.07" pos="-0.060 0 0" quat="1 0 1 0"/>
        <body name="RH_THIGH" pos="-0.060 -0.070 0">
          <inertial mass="3.1" pos="0.03 0 -0.14" diaginertia="0.030 0.030 0.0042"/>
          <joint name="RH_HFE" axis="0 1 0" range="-1.6 1.6"/>
          <geom class="collision" size="0.0375 0.03 0.14" pos="0 0 -0.14" type="box"/>
          <body name="RH_SHANK" pos="0 0 -0.285">
            <inertial mass="0.6" pos="0 0 -0.12" diaginertia="0.010 0.009 0.0011"/>
            <joint name="RH_KFE" axis="0 1 0" range="0.3 2.6"/>
            <geom class="collision" size="0.0175 0.12" pos="0 0 -0.15"/>
            <geom class="foot" pos="0 0 -0.31"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position class="affine" name="LF_HAA" joint="LF_HAA"/>
    <position class="affine" name="LF_HFE" joint="LF_HFE"/>
    <position class="affine" name="LF_KFE" joint="LF_KFE"/>
    <position class="affine" name="RF_HAA" joint="RF_HAA"/>
    <position class="affine" name="RF_HFE" joint="RF_HFE"/>
    <position class="affine" name="RF_KFE" joint="RF_KFE"/>
    <position class="affine" name="LH_HAA" joint="LH_HAA"/>
    <position class="affine" name="LH_HFE" joint="LH_HFE"/>
    <position class="affine" name="LH_KFE" joint="LH_KFE"/>
    <position class="affine" name="RH_HAA" joint="RH_HAA"/>
    <position class="affine" name="RH_HFE" joint="RH_HFE"/>
    <position class="affine" name="RH_KFE" joint="RH_KFE"/>
  </actuator>
</mujoco>
