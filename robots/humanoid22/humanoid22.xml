<!-- humanoid22: a 1.70 m, 55.655 kg humanoid with 22 actuated joints (12 legs, 2 waist, 8 arms).
     Link inertias come from the geoms (mass given per geom, uniform density within a geom);
     segment masses follow human segment-mass fractions, see README.md. -->
<mujoco model="humanoid22">
  <compiler angle="radian" autolimits="true" inertiafromgeom="true"/>
  <default>
    <joint damping="0.5" armature="0.02" frictionloss="0.1"/>
    <geom contype="1" conaffinity="0" condim="3" friction="0.9 0.02 0.01" rgba="0.7 0.7 0.75 1"/>
    <default class="foot"><geom type="box" condim="6" friction="1.0 0.02 0.01" rgba="0.15 0.15 0.15 1"/></default>
  </default>
  <worldbody>
    <body name="pelvis" pos="0 0 0.95">
      <freejoint name="floating_base"/>
      <geom name="pelvis" type="box" size="0.09 0.14 0.07" mass="8.755"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <body name="L_hip_yaw_link" pos="0 0.09 -0.06">
        <joint name="L_hip_yaw" axis="0 0 1" range="-0.8 0.8"/>
        <geom type="sphere" size="0.045" mass="0.4"/>
        <body name="L_hip_roll_link">
          <joint name="L_hip_roll" axis="1 0 0" range="-0.4 0.8"/>
          <geom type="sphere" size="0.05" mass="0.5"/>
          <body name="L_thigh">
            <joint name="L_hip_pitch" axis="0 1 0" range="-2.2 0.8"/>
            <geom name="L_thigh" type="capsule" fromto="0 0 -0.05 0 0 -0.38" size="0.06" mass="6.0"/>
            <body name="L_shank" pos="0 0 -0.42">
              <joint name="L_knee" axis="0 1 0" range="0 2.4"/>
              <geom name="L_shank" type="capsule" fromto="0 0 -0.04 0 0 -0.36" size="0.045" mass="2.6"/>
              <body name="L_ankle_pitch_link" pos="0 0 -0.40">
                <joint name="L_ankle_pitch" axis="0 1 0" range="-0.9 0.6"/>
                <geom type="sphere" size="0.03" mass="0.1"/>
                <body name="L_foot_link">
                  <joint name="L_ankle_roll" axis="1 0 0" range="-0.4 0.4"/>
                  <geom name="L_foot" class="foot" size="0.11 0.045 0.02" pos="0.04 0 -0.05" mass="0.9"/>
                  <site name="L_foot" pos="0.04 0 -0.07" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="R_hip_yaw_link" pos="0 -0.09 -0.06">
        <joint name="R_hip_yaw" axis="0 0 1" range="-0.8 0.8"/>
        <geom type="sphere" size="0.045" mass="0.4"/>
        <body name="R_hip_roll_link">
          <joint name="R_hip_roll" axis="1 0 0" range="-0.8 0.4"/>
          <geom type="sphere" size="0.05" mass="0.5"/>
          <body name="R_thigh">
            <joint name="R_hip_pitch" axis="0 1 0" range="-2.2 0.8"/>
            <geom name="R_thigh" type="capsule" fromto="0 0 -0.05 0 0 -0.38" size="0.06" mass="6.0"/>
            <body name="R_shank" pos="0 0 -0.42">
              <joint name="R_knee" axis="0 1 0" range="0 2.4"/>
              <geom name="R_shank" type="capsule" fromto="0 0 -0.04 0 0 -0.36" size="0.045" mass="2.6"/>
              <body name="R_ankle_pitch_link" pos="0 0 -0.40">
                <joint name="R_ankle_pitch" axis="0 1 0" range="-0.9 0.6"/>
                <geom type="sphere" size="0.03" mass="0.1"/>
                <body name="R_foot_link">
                  <joint name="R_ankle_roll" axis="1 0 0" range="-0.4 0.4"/>
                  <geom name="R_foot" class="foot" size="0.11 0.045 0.02" pos="0.04 0 -0.05" mass="0.9"/>
                  <site name="R_foot" pos="0.04 0 -0.07" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="waist_yaw_link" pos="0 0 0.1">
        <joint name="waist_yaw" axis="0 0 1" range="-1.0 1.0"/>
        <geom type="cylinder" size="0.07 0.03" mass="0.5"/>
        <body name="torso" pos="0 0 0.05">
          <joint name="waist_pitch" axis="0 1 0" range="-0.5 1.0"/>
          <geom name="torso" type="box" size="0.1 0.15 0.17" pos="0 0 0.2" mass="15.0"/>
          <geom name="head" type="sphere" size="0.1" pos="0 0 0.5" mass="4.0"/>
          <site name="head" pos="0 0 0.5" size="0.01"/>
          <body name="L_shoulder_pitch_link" pos="0 0.19 0.35">
            <joint name="L_shoulder_pitch" axis="0 1 0" range="-2.8 1.0"/>
            <geom type="sphere" size="0.04" mass="0.25"/>
            <body name="L_shoulder_roll_link">
              <joint name="L_shoulder_roll" axis="1 0 0" range="-0.3 2.5"/>
              <geom type="sphere" size="0.04" mass="0.25"/>
              <body name="L_upper_arm">
                <joint name="L_shoulder_yaw" axis="0 0 1" range="-1.5 1.5"/>
                <geom name="L_upper_arm" type="capsule" fromto="0 0 -0.04 0 0 -0.26" size="0.04" mass="1.5"/>
                <body name="L_forearm" pos="0 0 -0.28">
                  <joint name="L_elbow" axis="0 1 0" range="-2.5 0"/>
                  <geom name="L_forearm" type="capsule" fromto="0 0 -0.03 0 0 -0.25" size="0.035" mass="1.2"/>
                  <site name="L_hand" pos="0 0 -0.3" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
          <body name="R_shoulder_pitch_link" pos="0 -0.19 0.35">
            <joint name="R_shoulder_pitch" axis="0 1 0" range="-2.8 1.0"/>
            <geom type="sphere" size="0.04" mass="0.25"/>
            <body name="R_shoulder_roll_link">
              <joint name="R_shoulder_roll" axis="1 0 0" range="-2.5 0.3"/>
              <geom type="sphere" size="0.04" mass="0.25"/>
              <body name="R_upper_arm">
                <joint name="R_shoulder_yaw" axis="0 0 1" range="-1.5 1.5"/>
                <geom name="R_upper_arm" type="capsule" fromto="0 0 -0.04 0 0 -0.26" size="0.04" mass="1.5"/>
                <body name="R_forearm" pos="0 0 -0.28">
                  <joint name="R_elbow" axis="0 1 0" range="-2.5 0"/>
                  <geom name="R_forearm" type="capsule" fromto="0 0 -0.03 0 0 -0.25" size="0.035" mass="1.2"/>
                  <site name="R_hand" pos="0 0 -0.3" size="0.01"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="L_hip_yaw" joint="L_hip_yaw" ctrlrange="-60 60"/>
    <motor name="L_hip_roll" joint="L_hip_roll" ctrlrange="-100 100"/>
    <motor name="L_hip_pitch" joint="L_hip_pitch" ctrlrange="-150 150"/>
    <motor name="L_knee" joint="L_knee" ctrlrange="-150 150"/>
    <motor name="L_ankle_pitch" joint="L_ankle_pitch" ctrlrange="-120 120"/>
    <motor name="L_ankle_roll" joint="L_ankle_roll" ctrlrange="-60 60"/>
    <motor name="R_hip_yaw" joint="R_hip_yaw" ctrlrange="-60 60"/>
    <motor name="R_hip_roll" joint="R_hip_roll" ctrlrange="-100 100"/>
    <motor name="R_hip_pitch" joint="R_hip_pitch" ctrlrange="-150 150"/>
    <motor name="R_knee" joint="R_knee" ctrlrange="-150 150"/>
    <motor name="R_ankle_pitch" joint="R_ankle_pitch" ctrlrange="-120 120"/>
    <motor name="R_ankle_roll" joint="R_ankle_roll" ctrlrange="-60 60"/>
    <motor name="waist_yaw" joint="waist_yaw" ctrlrange="-80 80"/>
    <motor name="waist_pitch" joint="waist_pitch" ctrlrange="-80 80"/>
    <motor name="L_shoulder_pitch" joint="L_shoulder_pitch" ctrlrange="-40 40"/>
    <motor name="L_shoulder_roll" joint="L_shoulder_roll" ctrlrange="-40 40"/>
    <motor name="L_shoulder_yaw" joint="L_shoulder_yaw" ctrlrange="-20 20"/>
    <motor name="L_elbow" joint="L_elbow" ctrlrange="-25 25"/>
    <motor name="R_shoulder_pitch" joint="R_shoulder_pitch" ctrlrange="-40 40"/>
    <motor name="R_shoulder_roll" joint="R_shoulder_roll" ctrlrange="-40 40"/>
    <motor name="R_shoulder_yaw" joint="R_shoulder_yaw" ctrlrange="-20 20"/>
    <motor name="R_elbow" joint="R_elbow" ctrlrange="-25 25"/>
  </actuator>
</mujoco>
