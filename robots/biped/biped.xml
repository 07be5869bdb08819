<!-- biped: a small 4-DoF biped for evolved CTRNN gaits (hip and ankle pitch per leg, flat feet).
     8 x 16 x 5 cm pelvis, 15 cm legs, 13 x 7 cm feet; 1.0 kg. See README.md. -->
<mujoco model="biped">
  <compiler angle="radian" autolimits="true" inertiafromgeom="true"/>
  <default>
    <joint axis="0 1 0" damping="0.01" armature="0.0005"/>
    <geom contype="1" conaffinity="0" condim="3" friction="0.5 0.02 0.01" rgba="0.3 0.55 0.35 1"/>
    <default class="hip"><joint range="-1.0 1.0"/></default>
    <default class="ankle"><joint range="-0.8 0.8"/></default>
    <default class="leg"><geom type="capsule" size="0.01" fromto="0 0 0 0 0 -0.15"/></default>
  </default>
  <worldbody>
    <body name="pelvis" pos="0 0 0.19">
      <freejoint name="floating_base"/>
      <geom name="pelvis" type="box" size="0.04 0.08 0.025" mass="0.6" rgba="0.85 0.6 0.2 1"/>
      <site name="imu" pos="0 0 0" size="0.005"/>
      <body name="L_leg" pos="0 0.05 -0.02">
        <joint name="L_hip" class="hip"/><geom class="leg" mass="0.12"/>
        <body name="L_ankle_link" pos="0 0 -0.15">
          <joint name="L_ankle" class="ankle"/>
          <geom name="L_foot" type="box" size="0.065 0.035 0.008" pos="0.01 0 -0.012" mass="0.08" rgba="0.1 0.1 0.1 1"/>
          <site name="L_foot" pos="0.01 0 -0.02" size="0.004"/>
        </body>
      </body>
      <body name="R_leg" pos="0 -0.05 -0.02">
        <joint name="R_hip" class="hip"/><geom class="leg" mass="0.12"/>
        <body name="R_ankle_link" pos="0 0 -0.15">
          <joint name="R_ankle" class="ankle"/>
          <geom name="R_foot" type="box" size="0.065 0.035 0.008" pos="0.01 0 -0.012" mass="0.08" rgba="0.1 0.1 0.1 1"/>
          <site name="R_foot" pos="0.01 0 -0.02" size="0.004"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="L_hip" joint="L_hip" ctrlrange="-2.5 2.5"/>
    <motor name="L_ankle" joint="L_ankle" ctrlrange="-2.5 2.5"/>
    <motor name="R_hip" joint="R_hip" ctrlrange="-2.5 2.5"/>
    <motor name="R_ankle" joint="R_ankle" ctrlrange="-2.5 2.5"/>
  </actuator>
</mujoco>
