<!-- ANYmal-style naming (LF/RF/LH/RH, HAA/HFE/KFE), legs in ANYmal's file order, capsule links, the thigh
     joint offset forward from the abduction joint, right-leg abduction axes negated and knees zeroed bent:
     a model written by someone else, for the importer tests. -->
<mujoco model="anymal_like">
  <compiler angle="degree"/>
  <default>
    <joint damping="0.5" armature="0.01"/>
    <geom type="capsule" size="0.03" rgba=".6 .6 .6 1"/>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <body name="trunk" pos="0 0 0.6">
      <freejoint name="floating_base"/>
      <inertial pos="0 0 0" mass="20" diaginertia="0.3 0.8 0.9"/>
      <geom name="trunk_box" type="box" size="0.3 0.12 0.08"/>
      <body name="LF_HIP" pos="0.28 0.12 0">
        <joint name="LF_HAA" axis="1 0 0" range="-40 40"/>
        <inertial pos="0 0 0" mass="1.5" diaginertia="0.003 0.003 0.003"/>
        <body name="LF_THIGH" pos="0.06 0.08 0">
          <joint name="LF_HFE" axis="0 1 0" range="-60 150"/>
          <inertial pos="0 0 -0.12" mass="2" diaginertia="0.02 0.02 0.002"/>
          <geom fromto="0 0 -0.03 0 0 -0.22"/>
          <body name="LF_SHANK" pos="0 0 -0.25" euler="0 -30 0">
            <joint name="LF_KFE" axis="0 1 0" range="-130 -20" ref="0"/>
            <inertial pos="0 0 -0.12" mass="0.5" diaginertia="0.005 0.005 0.0005"/>
            <geom fromto="0 0 -0.03 0 0 -0.2" size="0.02"/>
            <body name="LF_FOOT" pos="0 0 -0.25">
              <geom type="sphere" size="0.03"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RF_HIP" pos="0.28 -0.12 0">
        <joint name="RF_HAA" axis="-1 0 0" range="-40 40"/>
        <inertial pos="0 0 0" mass="1.5" diaginertia="0.003 0.003 0.003"/>
        <body name="RF_THIGH" pos="0.06 -0.08 0">
          <joint name="RF_HFE" axis="0 1 0" range="-60 150"/>
          <inertial pos="0 0 -0.12" mass="2" diaginertia="0.02 0.02 0.002"/>
          <geom fromto="0 0 -0.03 0 0 -0.22"/>
          <body name="RF_SHANK" pos="0 0 -0.25" euler="0 -30 0">
            <joint name="RF_KFE" axis="0 1 0" range="-130 -20"/>
            <inertial pos="0 0 -0.12" mass="0.5" diaginertia="0.005 0.005 0.0005"/>
            <geom fromto="0 0 -0.03 0 0 -0.2" size="0.02"/>
            <body name="RF_FOOT" pos="0 0 -0.25">
              <geom type="sphere" size="0.03"/>
            </body>
          </body>
        </body>
      </body>
      <body name="LH_HIP" pos="-0.28 0.12 0">
        <joint name="LH_HAA" axis="1 0 0" range="-40 40"/>
        <inertial pos="0 0 0" mass="1.5" diaginertia="0.003 0.003 0.003"/>
        <body name="LH_THIGH" pos="-0.06 0.08 0">
          <joint name="LH_HFE" axis="0 1 0" range="-60 150"/>
          <inertial pos="0 0 -0.12" mass="2" diaginertia="0.02 0.02 0.002"/>
          <geom fromto="0 0 -0.03 0 0 -0.22"/>
          <body name="LH_SHANK" pos="0 0 -0.25" euler="0 -30 0">
            <joint name="LH_KFE" axis="0 1 0" range="-130 -20"/>
            <inertial pos="0 0 -0.12" mass="0.5" diaginertia="0.005 0.005 0.0005"/>
            <geom fromto="0 0 -0.03 0 0 -0.2" size="0.02"/>
            <body name="LH_FOOT" pos="0 0 -0.25">
              <geom type="sphere" size="0.03"/>
            </body>
          </body>
        </body>
      </body>
      <body name="RH_HIP" pos="-0.28 -0.12 0">
        <joint name="RH_HAA" axis="-1 0 0" range="-40 40"/>
        <inertial pos="0 0 0" mass="1.5" diaginertia="0.003 0.003 0.003"/>
        <body name="RH_THIGH" pos="-0.06 -0.08 0">
          <joint name="RH_HFE" axis="0 1 0" range="-60 150"/>
          <inertial pos="0 0 -0.12" mass="2" diaginertia="0.02 0.02 0.002"/>
          <geom fromto="0 0 -0.03 0 0 -0.22"/>
          <body name="RH_SHANK" pos="0 0 -0.25" euler="0 -30 0">
            <joint name="RH_KFE" axis="0 1 0" range="-130 -20"/>
            <inertial pos="0 0 -0.12" mass="0.5" diaginertia="0.005 0.005 0.0005"/>
            <geom fromto="0 0 -0.03 0 0 -0.2" size="0.02"/>
            <body name="RH_FOOT" pos="0 0 -0.25">
              <geom type="sphere" size="0.03"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="LF_HAA" ctrlrange="-80 80"/>
  </actuator>
</mujoco>
