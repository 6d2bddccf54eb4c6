<!-- An 18 kg research quadruped in the style of a public MuJoCo model from a large lab: every hinge turns
     about its body's z axis (the leg bodies are rotated instead), knees range over positive angles, general
     actuators with an affine bias, nested class names with slashes, camera mount bodies without mass, marker
     sites, a camera aimed at the torso, left legs listed first. Written for the metaloco importer tests. -->
<mujoco model="tq_barkour_style">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="bkvb">
      <geom contype="0" conaffinity="0"/>
      <default class="bkvb/collision">
        <geom group="3" contype="0" conaffinity="1" rgba="0.6 0.7 0.9 1"/>
        <default class="bkvb/collision/foot">
          <geom type="sphere" size="0.0175" rgba="1 0 0 1" solimp="0.015 1 0.031" friction="0.8 0.02 0.01"/>
        </default>
      </default>
      <site group="5"/>
      <default class="bkvb/marker">
        <site group="0" size="0.008"/>
      </default>
      <joint damping="0.05" armature="0.011"/>
      <general forcerange="-28 28" biastype="affine" gainprm="50 0 0" biasprm="0 -50 -0.5"/>
      <default class="bkvb/abduction">
        <joint range="-1.0472 1.0472"/>
        <general ctrlrange="-0.9472 0.9472"/>
      </default>
      <default class="bkvb/hip">
        <joint range="-1.54706 3.02902"/>
        <general ctrlrange="-1.44706 2.92902"/>
      </default>
      <default class="bkvb/knee">
        <joint range="0 2.44346"/>
        <general ctrlrange="0.1 2.34346" forcerange="-40 40"/>
      </default>
      <default class="bkvb/foot">
        <site size="0.01"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="torso" childclass="bkvb" pos="0 0 0.4">
      <freejoint name="torso"/>
      <camera name="track" pos="0.846 -1.465 0.916" xyaxes="0.866 0.500 0.000 -0.171 0.296 0.940" mode="trackcom"/>
      <inertial pos="0.0055 -0.0004 0.0084" quat="-0.0015 0.6949 -0.0002 0.7191" mass="9.5"
        diaginertia="0.2 0.17 0.07"/>
      <geom class="bkvb/collision" type="box" size="0.2 0.07 0.055"/>
      <geom class="bkvb/collision" type="capsule" size="0.04 0.05" pos="0.22 0 0.02" quat="1 1 0 0"/>
      <site name="imu_frame" pos="0.0107 -0.0003 -0.06" quat="0 0 0 1"/>
      <site name="base_frame"/>
      <!-- camera mounts -->
      <body pos="0.3176 0.017 0.065" quat="1 -1 1 -1">
        <site name="head_camera_frame"/>
        <camera name="realsense/depth" fovy="62" quat="0 1 0 0"/>
        <camera name="realsense/rgb" fovy="42.5" pos="0 0.015 0" quat="0 1 0 0"/>
      </body>
      <body pos="0.0863 0 0.1213" quat="1 -1 1 -1" name="oak/">
        <site name="handle_camera_frame"/>
      </body>
      <site name="marker_0" class="bkvb/marker" pos="-0.11 -0.117 0.062"/>
      <site name="marker_1" class="bkvb/marker" pos="-0.11 0.117 0.062"/>
      <site name="marker_2" class="bkvb/marker" pos="0.096 0.13 0.039"/>
      <body name="leg_front_left" pos="0.1717 0.0645 0" quat="0.707107 0 0.707107 0">
        <inertial pos="0 0.01 -0.02" mass="0.8" diaginertia="0.0014 0.0012 0.001"/>
        <joint name="abduction_front_left" class="bkvb/abduction"/>
        <geom class="bkvb/collision" type="cylinder" size="0.04 0.03" pos="0 0 -0.01"/>
        <body name="upper_leg_front_left" pos="0.01 0.0645 0" quat="0.707107 0.707107 0 0">
          <inertial pos="0.08 -0.01 0" quat="0.5 0.5 0.5 0.5" mass="1.2" diaginertia="0.0056 0.0052 0.0013"/>
          <joint name="hip_front_left" class="bkvb/hip"/>
          <geom class="bkvb/collision" type="capsule" size="0.02" fromto="0.02 0 0 0.18 0 0"/>
          <body name="lower_leg_front_left" pos="0.21 0 0" quat="0.984727 0 0 0.174108">
            <inertial pos="0.0907869 -0.0621107 0" mass="0.22" diaginertia="0.0014 0.0014 3e-05"/>
            <joint name="knee_front_left" class="bkvb/knee"/>
            <geom class="bkvb/collision" type="capsule" size="0.011" fromto="0 0 0 0.156153 -0.10683 0"/>
            <geom class="bkvb/collision/foot" pos="0.181574 -0.124221 0"/>
            <site name="foot_front_left" class="bkvb/foot" pos="0.181574 -0.124221 0"/>
          </body>
        </body>
      </body>
      <body name="leg_hind_left" pos="-0.1717 0.0645 0" quat="0.707107 0 0.707107 0">
        <inertial pos="0 0.01 -0.02" mass="0.8" diaginertia="0.0014 0.0012 0.001"/>
        <joint name="abduction_hind_left" class="bkvb/abduction"/>
        <geom class="bkvb/collision" type="cylinder" size="0.04 0.03" pos="0 0 -0.01"/>
        <body name="upper_leg_hind_left" pos="0.01 0.0645 0" quat="0.707107 0.707107 0 0">
          <inertial pos="0.08 -0.01 0" quat="0.5 0.5 0.5 0.5" mass="1.2" diaginertia="0.0056 0.0052 0.0013"/>
          <joint name="hip_hind_left" class="bkvb/hip"/>
          <geom class="bkvb/collision" type="capsule" size="0.02" fromto="0.02 0 0 0.18 0 0"/>
          <body name="lower_leg_hind_left" pos="0.21 0 0" quat="0.984727 0 0 0.174108">
            <inertial pos="0.0907869 -0.0621107 0" mass="0.22" diaginertia="0.0014 0.0014 3e-05"/>
            <joint name="knee_hind_left" class="bkvb/knee"/>
            <geom class="bkvb/collision" type="capsule" size="0.011" fromto="0 0 0 0.156153 -0.10683 0"/>
            <geom class="bkvb/collision/foot" pos="0.181574 -0.124221 0"/>
            <site name="foot_hind_left" class="bkvb/foot" pos="0.181574 -0.124221 0"/>
          </body>
        </body>
      </body>
      <body name="leg_front_right" pos="0.1717 -0.0645 0" quat="0.707107 0 0.707107 0">
        <inertial pos="0 -0.01 -0.02" mass="0.8" diaginertia="0.0014 0.0012 0.001"/>
        <joint name="abduction_front_right" class="bkvb/abduction"/>
        <geom class="bkvb/collision" type="cylinder" size="0.04 0.03" pos="0 0 -0.01"/>
        <body name="upper_leg_front_right" pos="0.01 -0.0645 0" quat="0.707107 0.707107 0 0">
          <inertial pos="0.08 -0.01 0" quat="0.5 0.5 0.5 0.5" mass="1.2" diaginertia="0.0056 0.0052 0.0013"/>
          <joint name="hip_front_right" class="bkvb/hip"/>
          <geom class="bkvb/collision" type="capsule" size="0.02" fromto="0.02 0 0 0.18 0 0"/>
          <body name="lower_leg_front_right" pos="0.21 0 0" quat="0.984727 0 0 0.174108">
            <inertial pos="0.0907869 -0.0621107 0" mass="0.22" diaginertia="0.0014 0.0014 3e-05"/>
            <joint name="knee_front_right" class="bkvb/knee"/>
            <geom class="bkvb/collision" type="capsule" size="0.011" fromto="0 0 0 0.156153 -0.10683 0"/>
            <geom class="bkvb/collision/foot" pos="0.181574 -0.124221 0"/>
            <site name="foot_front_right" class="bkvb/foot" pos="0.181574 -0.124221 0"/>
          </body>
        </body>
      </body>
      <body name="leg_hind_right" pos="-0.1717 -0.0645 0" quat="0.707107 0 0.707107 0">
        <inertial pos="0 -0.01 -0.02" mass="0.8" diaginertia="0.0014 0.0012 0.001"/>
        <joint name="abduction_hind_right" class="bkvb/abduction"/>
        <geom class="bkvb/collision" type="cylinder" size="0.04 0.03" pos="0 0 -0.01"/>
        <body name="upper_leg_hind_right" pos="0.01 -0.0645 0" quat="0.707107 0.707107 0 0">
          <inertial pos="0.08 -0.01 0" quat="0.5 0.5 0.5 0.5" mass="1.2" diaginertia="0.0056 0.0052 0.0013"/>
          <joint name="hip_hind_right" class="bkvb/hip"/>
          <geom class="bkvb/collision" type="capsule" size="0.02" fromto="0.02 0 0 0.18 0 0"/>
          <body name="lower_leg_hind_right" pos="0.21 0 0" quat="0.984727 0 0 0.174108">
            <inertial pos="0.0907869 -0.0621107 0" mass="0.22" diaginertia="0.0014 0.0014 3e-05"/>
            <joint name="knee_hind_right" class="bkvb/knee"/>
            <geom class="bkvb/collision" type="capsule" size="0.011" fromto="0 0 0 0.156153 -0.10683 0"/>
            <geom class="bkvb/collision/foot" pos="0.181574 -0.124221 0"/>
            <site name="foot_hind_right" class="bkvb/foot" pos="0.181574 -0.124221 0"/>
          </body>
        </body>
      </body>
    </body>
    <camera name="follow" mode="targetbody" target="torso" pos="1.5 -1.5 1"/>
  </worldbody>

  <actuator>
    <general name="abduction_front_left" class="bkvb/abduction" joint="abduction_front_left"/>
    <general name="hip_front_left" class="bkvb/hip" joint="hip_front_left"/>
    <general name="knee_front_left" class="bkvb/knee" joint="knee_front_left"/>
    <general name="abduction_hind_left" class="bkvb/abduction" joint="abduction_hind_left"/>
    <general name="hip_hind_left" class="bkvb/hip" joint="hip_hind_left"/>
    <general name="knee_hind_left" class="bkvb/knee" joint="knee_hind_left"/>
    <general name="abduction_front_right" class="bkvb/abduction" joint="abduction_front_right"/>
    <general name="hip_front_right" class="bkvb/hip" joint="hip_front_right"/>
    <general name="knee_front_right" class="bkvb/knee" joint="knee_front_right"/>
    <general name="abduction_hind_right" class="bkvb/abduction" joint="abduction_hind_right"/>
    <general name="hip_hind_right" class="bkvb/hip" joint="hip_hind_right"/>
    <general name="knee_hind_right" class="bkvb/knee" joint="knee_hind_right"/>
  </actuator>

  <sensor>
    <jointpos joint="abduction_front_left" name="abduction_front_left_pos"/>
    <jointpos joint="hip_front_left" name="hip_front_left_pos"/>
    <jointpos joint="knee_front_left" name="knee_front_left_pos"/>
    <jointpos joint="abduction_hind_left" name="abduction_hind_left_pos"/>
    <jointpos joint="hip_hind_left" name="hip_hind_left_pos"/>
    <jointpos joint="knee_hind_left" name="knee_hind_left_pos"/>
    <jointpos joint="abduction_front_right" name="abduction_front_right_pos"/>
    <jointpos joint="hip_front_right" name="hip_front_right_pos"/>
    <jointpos joint="knee_front_right" name="knee_front_right_pos"/>
    <jointpos joint="abduction_hind_right" name="abduction_hind_right_pos"/>
    <jointpos joint="hip_hind_right" name="hip_hind_right_pos"/>
    <jointpos joint="knee_hind_right" name="knee_hind_right_pos"/>
    <gyro site="imu_frame" name="gyro"/>
    <accelerometer site="imu_frame" name="accelerometer"/>
    <framequat objtype="site" objname="imu_frame" name="orientation"/>
  </sensor>
</mujoco>
