<!-- A 45 kg quadruped in the style of the public descriptions of a well-known Swiss research robot: the knees
     face each other (front knees bend backward, hind knees forward), each hip frame is rotated 90 degrees about
     z so the HFE and KFE axes are written along the local x axis, right legs' axes point the other way
     ("-1 0 0"), the thigh steps 0.1 m outward to the knee and the shank puts the foot 0.088 m ahead of the
     knee on the front legs and behind it on the hind legs. Legs LF/RF/LH/RH with HAA/HFE/KFE joints, default
     classes, a light and a camera. Written for the metaloco importer tests. -->
<mujoco model="tq_anymal_style">
  <compiler angle="radian" autolimits="true"/>
  <option cone="elliptic" impratio="100"/>
  <default>
    <default class="quad">
      <joint damping="1" frictionloss="0.1"/>
      <default class="collision">
        <geom group="3" type="cylinder"/>
        <default class="foot">
          <geom type="sphere" size="0.03" priority="1" condim="6" friction="0.8 0.02 0.01"/>
        </default>
      </default>
    </default>
  </default>
  <worldbody>
    <light name="key" mode="targetbodycom" target="base" pos="0 -1 2"/>
    <body name="base" pos="0 0 0.62" childclass="quad">
      <camera name="track" mode="trackcom" pos="0 -2 0.5" xyaxes="1 0 0 0 0.3 1"/>
      <freejoint/>
      <inertial mass="19.2" pos="0.0025 0 0.05" quat="0.5 0.5 0.5 0.5" diaginertia="0.64 0.62 0.22"/>
      <geom class="collision" size="0.29 0.07 0.09" type="box"/>
      <geom class="collision" size="0.09 0.0725" pos="0.2175 0.07 0" quat="0.707107 0 0.707107 0"/>
      <geom class="collision" size="0.09 0.0725" pos="-0.2175 -0.07 0" quat="0.707107 0 0.707107 0"/>
      <body name="LF_HIP" pos="0.2999 0.104 0" quat="0.707107 0 0 0.707107">
        <inertial mass="2.78" pos="0.015 -0.056 -0.008" diaginertia="0.0059 0.0049 0.0033"/>
        <joint name="LF_HAA" axis="0 -1 0" range="-0.6 0.6"/>
        <geom class="collision" size="0.05 0.04" pos="0 -0.06 0" quat="0.707107 0 0.707107 0"/>
        <body name="LF_THIGH" pos="0.084 -0.06 0">
          <inertial mass="3.07" pos="0.03 0 -0.14" diaginertia="0.0300 0.0299 0.0042"/>
          <joint name="LF_HFE" axis="1 0 0" range="-1.6 1.6"/>
          <geom class="collision" size="0.035 0.03 0.12" pos="0.05 0 -0.13" type="box"/>
          <body name="LF_SHANK" pos="0.1 0 -0.285">
            <inertial mass="0.34" pos="0 -0.04 -0.12" diaginertia="0.0102 0.0092 0.0011"/>
            <joint name="LF_KFE" axis="1 0 0" range="-2.328 -0.028"/>
            <geom class="collision" size="0.02 0.1" pos="0.013 -0.044 -0.15"/>
            <body name="LF_FOOT" pos="0.013 -0.088 -0.315">
              <inertial mass="0.25" pos="0 0 0" diaginertia="0.0001 0.0001 0.0001"/>
              <geom class="foot"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RF_HIP" pos="0.2999 -0.104 0" quat="0.707107 0 0 0.707107">
        <inertial mass="2.78" pos="-0.015 -0.056 -0.008" diaginertia="0.0059 0.0049 0.0033"/>
        <joint name="RF_HAA" axis="0 1 0" range="-0.6 0.6"/>
        <geom class="collision" size="0.05 0.04" pos="0 -0.06 0" quat="0.707107 0 0.707107 0"/>
        <body name="RF_THIGH" pos="-0.084 -0.06 0">
          <inertial mass="3.07" pos="-0.03 0 -0.14" diaginertia="0.0300 0.0299 0.0042"/>
          <joint name="RF_HFE" axis="-1 0 0" range="-1.6 1.6"/>
          <geom class="collision" size="0.035 0.03 0.12" pos="-0.05 0 -0.13" type="box"/>
          <body name="RF_SHANK" pos="-0.1 0 -0.285">
            <inertial mass="0.34" pos="0 -0.04 -0.12" diaginertia="0.0102 0.0092 0.0011"/>
            <joint name="RF_KFE" axis="-1 0 0" range="0.028 2.328"/>
            <geom class="collision" size="0.02 0.1" pos="-0.013 -0.044 -0.15"/>
            <body name="RF_FOOT" pos="-0.013 -0.088 -0.315">
              <inertial mass="0.25" pos="0 0 0" diaginertia="0.0001 0.0001 0.0001"/>
              <geom class="foot"/>
            </body>
          </body>
        </body>
      </body>
      <body name="LH_HIP" pos="-0.2999 0.104 0" quat="0.707107 0 0 0.707107">
        <inertial mass="2.78" pos="0.015 0.056 -0.008" diaginertia="0.0059 0.0049 0.0033"/>
        <joint name="LH_HAA" axis="0 -1 0" range="-0.6 0.6"/>
        <geom class="collision" size="0.05 0.04" pos="0 0.06 0" quat="0.707107 0 0.707107 0"/>
        <body name="LH_THIGH" pos="0.084 0.06 0">
          <inertial mass="3.07" pos="0.03 0 -0.14" diaginertia="0.0300 0.0299 0.0042"/>
          <joint name="LH_HFE" axis="1 0 0" range="-1.6 1.6"/>
          <geom class="collision" size="0.035 0.03 0.12" pos="0.05 0 -0.13" type="box"/>
          <body name="LH_SHANK" pos="0.1 0 -0.285">
            <inertial mass="0.34" pos="0 0.04 -0.12" diaginertia="0.0102 0.0092 0.0011"/>
            <joint name="LH_KFE" axis="1 0 0" range="0.028 2.328"/>
            <geom class="collision" size="0.02 0.1" pos="0.013 0.044 -0.15"/>
            <body name="LH_FOOT" pos="0.013 0.088 -0.315">
              <inertial mass="0.25" pos="0 0 0" diaginertia="0.0001 0.0001 0.0001"/>
              <geom class="foot"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RH_HIP" pos="-0.2999 -0.104 0" quat="0.707107 0 0 0.707107">
        <inertial mass="2.78" pos="-0.015 0.056 -0.008" diaginertia="0.0059 0.0049 0.0033"/>
        <joint name="RH_HAA" axis="0 1 0" range="-0.6 0.6"/>
        <geom class="collision" size="0.05 0.04" pos="0 0.06 0" quat="0.707107 0 0.707107 0"/>
        <body name="RH_THIGH" pos="-0.084 0.06 0">
          <inertial mass="3.07" pos="-0.03 0 -0.14" diaginertia="0.0300 0.0299 0.0042"/>
          <joint name="RH_HFE" axis="-1 0 0" range="-1.6 1.6"/>
          <geom class="collision" size="0.035 0.03 0.12" pos="-0.05 0 -0.13" type="box"/>
          <body name="RH_SHANK" pos="-0.1 0 -0.285">
            <inertial mass="0.34" pos="0 0.04 -0.12" diaginertia="0.0102 0.0092 0.0011"/>
            <joint name="RH_KFE" axis="-1 0 0" range="-2.328 -0.028"/>
            <geom class="collision" size="0.02 0.1" pos="-0.013 0.044 -0.15"/>
            <body name="RH_FOOT" pos="-0.013 0.088 -0.315">
              <inertial mass="0.25" pos="0 0 0" diaginertia="0.0001 0.0001 0.0001"/>
              <geom class="foot"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
