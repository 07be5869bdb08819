<!-- quadruped-ctrnn: a small 12-DoF quadruped for evolved CTRNN gaits (hip, knee, ankle pitch per leg).
     24 x 14 x 5 cm body, 8 cm thigh and shank, 3 cm toe; 1.28 kg. See README.md. -->
<mujoco model="quadruped-ctrnn">
  <compiler angle="radian" autolimits="true" inertiafromgeom="true"/>
  <default>
    <joint axis="0 1 0" damping="0.01" armature="0.0005"/>
    <geom contype="1" conaffinity="0" condim="3" friction="0.5 0.02 0.01" rgba="0.25 0.4 0.6 1"/>
    <default class="hip"><joint range="-1.2 1.2"/></default>
    <default class="knee"><joint range="-2.0 0.5"/></default>
    <default class="ankle"><joint range="-1.2 1.5"/></default>
    <default class="thigh"><geom type="capsule" size="0.008" fromto="0 0 0 0 0 -0.08"/></default>
    <default class="shank"><geom type="capsule" size="0.006" fromto="0 0 0 0 0 -0.08"/></default>
    <default class="toe"><geom type="capsule" size="0.005" fromto="0 0 0 0 0 -0.018"/></default>
    <default class="foot"><geom type="sphere" size="0.012" pos="0 0 -0.03" rgba="0.1 0.1 0.1 1"/></default>
  </default>
  <worldbody>
    <body name="body" pos="0 0 0.201">
      <freejoint name="floating_base"/>
      <geom name="body" type="box" size="0.12 0.07 0.025" mass="0.8" rgba="0.85 0.6 0.2 1"/>
      <site name="imu" pos="0 0 0" size="0.005"/>
      <body name="FL_thigh" pos="0.1 0.08 -0.01">
        <joint name="FL_hip" class="hip"/><geom class="thigh" mass="0.06"/>
        <body name="FL_shank" pos="0 0 -0.08">
          <joint name="FL_knee" class="knee"/><geom class="shank" mass="0.04"/>
          <body name="FL_toe" pos="0 0 -0.08">
            <joint name="FL_ankle" class="ankle"/><geom class="toe" mass="0.01"/>
            <geom name="FL_foot" class="foot" mass="0.01"/><site name="FL_foot" pos="0 0 -0.03" size="0.004"/>
          </body>
        </body>
      </body>
      <body name="FR_thigh" pos="0.1 -0.08 -0.01">
        <joint name="FR_hip" class="hip"/><geom class="thigh" mass="0.06"/>
        <body name="FR_shank" pos="0 0 -0.08">
          <joint name="FR_knee" class="knee"/><geom class="shank" mass="0.04"/>
          <body name="FR_toe" pos="0 0 -0.08">
            <joint name="FR_ankle" class="ankle"/><geom class="toe" mass="0.01"/>
            <geom name="FR_foot" class="foot" mass="0.01"/><site name="FR_foot" pos="0 0 -0.03" size="0.004"/>
          </body>
        </body>
      </body>
      <body name="HL_thigh" pos="-0.1 0.08 -0.01">
        <joint name="HL_hip" class="hip"/><geom class="thigh" mass="0.06"/>
        <body name="HL_shank" pos="0 0 -0.08">
          <joint name="HL_knee" class="knee"/><geom class="shank" mass="0.04"/>
          <body name="HL_toe" pos="0 0 -0.08">
            <joint name="HL_ankle" class="ankle"/><geom class="toe" mass="0.01"/>
            <geom name="HL_foot" class="foot" mass="0.01"/><site name="HL_foot" pos="0 0 -0.03" size="0.004"/>
          </body>
        </body>
      </body>
      <body name="HR_thigh" pos="-0.1 -0.08 -0.01">
        <joint name="HR_hip" class="hip"/><geom class="thigh" mass="0.06"/>
        <body name="HR_shank" pos="0 0 -0.08">
          <joint name="HR_knee" class="knee"/><geom class="shank" mass="0.04"/>
          <body name="HR_toe" pos="0 0 -0.08">
            <joint name="HR_ankle" class="ankle"/><geom class="toe" mass="0.01"/>
            <geom name="HR_foot" class="foot" mass="0.01"/><site name="HR_foot" pos="0 0 -0.03" size="0.004"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="FL_hip" joint="FL_hip" ctrlrange="-1.5 1.5"/>
    <motor name="FL_knee" joint="FL_knee" ctrlrange="-1.5 1.5"/>
    <motor name="FL_ankle" joint="FL_ankle" ctrlrange="-1.5 1.5"/>
    <motor name="FR_hip" joint="FR_hip" ctrlrange="-1.5 1.5"/>
    <motor name="FR_knee" joint="FR_knee" ctrlrange="-1.5 1.5"/>
    <motor name="FR_ankle" joint="FR_ankle" ctrlrange="-1.5 1.5"/>
    <motor name="HL_hip" joint="HL_hip" ctrlrange="-1.5 1.5"/>
    <motor name="HL_knee" joint="HL_knee" ctrlrange="-1.5 1.5"/>
    <motor name="HL_ankle" joint="HL_ankle" ctrlrange="-1.5 1.5"/>
    <motor name="HR_hip" joint="HR_hip" ctrlrange="-1.5 1.5"/>
    <motor name="HR_knee" joint="HR_knee" ctrlrange="-1.5 1.5"/>
    <motor name="HR_ankle" joint="HR_ankle" ctrlrange="-1.5 1.5"/>
  </actuator>
</mujoco>
