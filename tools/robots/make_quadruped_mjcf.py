"""Write the MJCF of a Unitree-class 12-DoF quadruped from its published link parameters.

The four legs of such a robot are mirror images: writing each by hand invites sign slips, so this
generator writes them from one table per robot (masses [kg], centres of mass [m], principal inertias
[kg m^2], offsets [m], joint ranges [rad], torque limits [N m]). Run it to regenerate:

    uv run python tools/robots/make_quadruped_mjcf.py a1 > robots/a1/a1.xml
    uv run python tools/robots/make_quadruped_mjcf.py aliengo > robots/aliengo/aliengo.xml
"""

from __future__ import annotations

import sys

# Figures: the manufacturer's published URDF link tables (unitree_ros, a1_description and
# aliengo_description), rounded; see each robot's README.
ROBOTS = {
    "a1": dict(
        trunk=dict(
            mass=4.713,
            com=(0.012731, 0.002186, 0.000515),
            inertia=(0.01683993, 0.056579028, 0.064713601),
            size=(0.1335, 0.097, 0.057),
        ),
        hip=dict(
            offset=(0.183, 0.047, 0.0),
            mass=0.696,
            com=(-0.003311, 0.000635, 0.000031),
            inertia=(0.000469246, 0.00080749, 0.000552929),
            radius=0.046,
            length=0.04,
        ),
        thigh=dict(
            offset=(0.0, 0.08505, 0.0),
            mass=1.013,
            com=(-0.003237, -0.022327, -0.027326),
            inertia=(0.005529065, 0.005139339, 0.001367788),
            length=0.2,
            half_width=(0.0245, 0.017),
        ),
        calf=dict(
            mass=0.166,
            com=(0.006435, 0.0, -0.107388),
            inertia=(0.002997972, 0.003014022, 0.000032426),
            length=0.2,
            radius=0.013,
        ),
        foot=dict(mass=0.06, radius=0.02),
        ranges=dict(hip=(-0.802851, 0.802851), thigh=(-1.0472, 4.18879), calf=(-2.69653, -0.916298)),
        torque=dict(hip=33.5, thigh=33.5, calf=33.5),
        armature=0.008,
        damping=0.05,
        friction=0.2,
    ),
    "aliengo": dict(
        trunk=dict(
            mass=9.041,
            com=(0.008465, 0.004045, -0.000763),
            inertia=(0.033260231, 0.16117211, 0.17460442),
            size=(0.3235, 0.075, 0.056),
        ),
        hip=dict(
            offset=(0.2399, 0.051, 0.0),
            mass=1.993,
            com=(-0.022191, 0.015144, -0.000015),
            inertia=(0.002903894, 0.004907517, 0.005586944),
            radius=0.046,
            length=0.0418,
        ),
        thigh=dict(
            offset=(0.0, 0.083, 0.0),
            mass=0.639,
            com=(-0.005607, -0.003877, -0.048199),
            inertia=(0.005666803, 0.005847229, 0.000369811),
            length=0.25,
            half_width=(0.0187, 0.0215),
        ),
        calf=dict(
            mass=0.207,
            com=(0.002781, 0.000063, -0.142518),
            inertia=(0.006341369, 0.006355157, 0.000039188),
            length=0.25,
            radius=0.0125,
        ),
        foot=dict(mass=0.06, radius=0.0265),
        ranges=dict(hip=(-1.2217, 1.2217), thigh=(-0.524, 3.927), calf=(-2.775, -0.646)),
        torque=dict(hip=44.0, thigh=44.0, calf=55.0),
        armature=0.02,
        damping=0.1,
        friction=0.2,
    ),
}

LEGS = (("FR", 1, -1), ("FL", 1, 1), ("RR", -1, -1), ("RL", -1, 1))  # name, x sign, y sign


def fmt(values) -> str:
    return " ".join(f"{v:.9g}" for v in values)


def leg_xml(name: str, sx: int, sy: int, r: dict) -> str:
    hip, thigh, calf, foot = r["hip"], r["thigh"], r["calf"], r["foot"]
    hip_pos = (sx * hip["offset"][0], sy * hip["offset"][1], 0.0)
    hip_com = (sx * hip["com"][0], sy * hip["com"][1], hip["com"][2])
    thigh_pos = (0.0, sy * thigh["offset"][1], 0.0)
    thigh_com = (thigh["com"][0], sy * thigh["com"][1], thigh["com"][2])
    calf_com = calf["com"]
    lt, lc = thigh["length"], calf["length"]
    hx, hy = thigh["half_width"]
    return f"""
      <body name="{name}_hip" pos="{fmt(hip_pos)}">
        <joint name="{name}_hip_joint" class="hip"/>
        <inertial pos="{fmt(hip_com)}" mass="{hip["mass"]}" diaginertia="{fmt(hip["inertia"])}"/>
        <geom class="collision" type="cylinder" size="{hip["radius"]} {hip["length"] / 2}" quat="0.7071068 0.7071068 0 0"/>
        <body name="{name}_thigh" pos="{fmt(thigh_pos)}">
          <joint name="{name}_thigh_joint" class="thigh"/>
          <inertial pos="{fmt(thigh_com)}" mass="{thigh["mass"]}" diaginertia="{fmt(thigh["inertia"])}"/>
          <geom class="collision" type="box" size="{hx} {hy} {lt / 2}" pos="0 0 {-lt / 2}"/>
          <body name="{name}_calf" pos="0 0 {-lt}">
            <joint name="{name}_calf_joint" class="calf"/>
            <inertial pos="{fmt(calf_com)}" mass="{calf["mass"]}" diaginertia="{fmt(calf["inertia"])}"/>
            <geom name="{name}_calf" class="collision" type="capsule" size="{calf["radius"]}" fromto="0 0 0 0 0 {-lc + foot["radius"]}"/>
            <body name="{name}_foot_link" pos="0 0 {-lc}">
              <inertial pos="0 0 0" mass="{foot["mass"]}" diaginertia="{fmt([0.4 * foot["mass"] * foot["radius"] ** 2] * 3)}"/>
              <geom name="{name}_foot" class="foot" type="sphere" size="{foot["radius"]}"/>
              <site name="{name}_foot" pos="0 0 0" size="0.01"/>
            </body>
          </body>
        </body>
      </body>"""


def robot_xml(robot: str) -> str:
    r = ROBOTS[robot]
    t = r["trunk"]
    rng, tq = r["ranges"], r["torque"]
    legs = "".join(leg_xml(n, sx, sy, r) for n, sx, sy in LEGS)
    motors = "\n".join(
        f'    <motor name="{n}_{j}" joint="{n}_{j}_joint" ctrlrange="{-tq[j]} {tq[j]}"/>'
        for n, _, _ in LEGS
        for j in ("hip", "thigh", "calf")
    )
    return f"""<!-- {robot}: generated by tools/robots/make_quadruped_mjcf.py; edit the table there, not this file. -->
<mujoco model="{robot}">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <joint damping="{r["damping"]}" armature="{r["armature"]}" frictionloss="{r["friction"]}"/>
    <geom contype="1" conaffinity="0" condim="3" friction="0.8 0.02 0.01" rgba="0.35 0.35 0.4 1"/>
    <default class="collision"><geom/></default>
    <default class="foot"><geom condim="6" friction="0.8 0.02 0.01" rgba="0.1 0.1 0.1 1"/></default>
    <default class="hip"><joint axis="1 0 0" range="{fmt(rng["hip"])}"/></default>
    <default class="thigh"><joint axis="0 1 0" range="{fmt(rng["thigh"])}"/></default>
    <default class="calf"><joint axis="0 1 0" range="{fmt(rng["calf"])}"/></default>
  </default>
  <worldbody>
    <body name="trunk" pos="0 0 0.4">
      <freejoint name="floating_base"/>
      <inertial pos="{fmt(t["com"])}" mass="{t["mass"]}" diaginertia="{fmt(t["inertia"])}"/>
      <geom name="trunk" class="collision" type="box" size="{fmt(t["size"])}" rgba="0.8 0.6 0.2 1"/>
      <site name="imu" pos="0 0 0" size="0.01"/>{legs}
    </body>
  </worldbody>
  <actuator>
{motors}
  </actuator>
</mujoco>
"""


if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in ROBOTS:
        sys.exit(f"usage: make_quadruped_mjcf.py {{{'|'.join(ROBOTS)}}}")
    sys.stdout.write(robot_xml(sys.argv[1]))
