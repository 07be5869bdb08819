<!-- rhex: RHex-class hexapod, six one-DoF legs with radial compliance.
     Chassis 48 x 22 x 12.5 cm, hip height 15.5 cm; see README.md for the figures' sources. -->
<mujoco model="rhex">
  <compiler angle="radian" autolimits="true" inertiafromgeom="true"/>
  <default>
    <joint damping="0.02" armature="0.005"/>
    <geom contype="1" conaffinity="0" condim="3" friction="1.0 0.02 0.01" rgba="0.3 0.3 0.35 1"/>
    <default class="hip"><joint axis="0 1 0"/></default>
    <!-- passive radial compliance of the leg: k = 3000 N/m, critically damped-ish -->
    <default class="spring"><joint type="slide" axis="0 0 1" range="-0.04 0.01" stiffness="3000" damping="15" armature="0"/></default>
    <default class="leg"><geom type="capsule" size="0.008" fromto="0 0 0 0 0 -0.125" rgba="0.1 0.1 0.1 1"/></default>
    <default class="foot"><geom type="sphere" size="0.015" pos="0 0 -0.14" rgba="0.1 0.1 0.1 1"/></default>
  </default>
  <worldbody>
    <body name="chassis" pos="0 0 0.155">
      <freejoint name="floating_base"/>
      <geom name="chassis" type="box" size="0.24 0.11 0.0625" mass="6.2" rgba="0.85 0.75 0.2 1"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <body name="L1_hip" pos="0.20 0.125 0"><joint name="L1_hip" class="hip"/><geom type="cylinder" size="0.015 0.01" quat="0.7071068 0.7071068 0 0" mass="0.05"/>
        <body name="L1_leg"><joint name="L1_spring" class="spring"/><geom class="leg" mass="0.08"/><geom name="L1_foot" class="foot" mass="0.04"/><site name="L1_foot" pos="0 0 -0.14" size="0.005"/></body></body>
      <body name="L2_hip" pos="0.0 0.125 0"><joint name="L2_hip" class="hip"/><geom type="cylinder" size="0.015 0.01" quat="0.7071068 0.7071068 0 0" mass="0.05"/>
        <body name="L2_leg"><joint name="L2_spring" class="spring"/><geom class="leg" mass="0.08"/><geom name="L2_foot" class="foot" mass="0.04"/><site name="L2_foot" pos="0 0 -0.14" size="0.005"/></body></body>
      <body name="L3_hip" pos="-0.20 0.125 0"><joint name="L3_hip" class="hip"/><geom type="cylinder" size="0.015 0.01" quat="0.7071068 0.7071068 0 0" mass="0.05"/>
        <body name="L3_leg"><joint name="L3_spring" class="spring"/><geom class="leg" mass="0.08"/><geom name="L3_foot" class="foot" mass="0.04"/><site name="L3_foot" pos="0 0 -0.14" size="0.005"/></body></body>
      <body name="R1_hip" pos="0.20 -0.125 0"><joint name="R1_hip" class="hip"/><geom type="cylinder" size="0.015 0.01" quat="0.7071068 0.7071068 0 0" mass="0.05"/>
        <body name="R1_leg"><joint name="R1_spring" class="spring"/><geom class="leg" mass="0.08"/><geom name="R1_foot" class="foot" mass="0.04"/><site name="R1_foot" pos="0 0 -0.14" size="0.005"/></body></body>
      <body name="R2_hip" pos="0.0 -0.125 0"><joint name="R2_hip" class="hip"/><geom type="cylinder" size="0.015 0.01" quat="0.7071068 0.7071068 0 0" mass="0.05"/>
        <body name="R2_leg"><joint name="R2_spring" class="spring"/><geom class="leg" mass="0.08"/><geom name="R2_foot" class="foot" mass="0.04"/><site name="R2_foot" pos="0 0 -0.14" size="0.005"/></body></body>
      <body name="R3_hip" pos="-0.20 -0.125 0"><joint name="R3_hip" class="hip"/><geom type="cylinder" size="0.015 0.01" quat="0.7071068 0.7071068 0 0" mass="0.05"/>
        <body name="R3_leg"><joint name="R3_spring" class="spring"/><geom class="leg" mass="0.08"/><geom name="R3_foot" class="foot" mass="0.04"/><site name="R3_foot" pos="0 0 -0.14" size="0.005"/></body></body>
    </body>
  </worldbody>
  <actuator>
    <motor name="L1_hip" joint="L1_hip" ctrlrange="-12 12"/>
    <motor name="L2_hip" joint="L2_hip" ctrlrange="-12 12"/>
    <motor name="L3_hip" joint="L3_hip" ctrlrange="-12 12"/>
    <motor name="R1_hip" joint="R1_hip" ctrlrange="-12 12"/>
    <motor name="R2_hip" joint="R2_hip" ctrlrange="-12 12"/>
    <motor name="R3_hip" joint="R3_hip" ctrlrange="-12 12"/>
  </actuator>
</mujoco>
