"""Falls when humanoid22 switches from the library's walk to its crouch mid-stride, by how the crouch takes over.

    uv run python tools/scheduler/handover_table.py [--switches 12] [--vx 0.5]

Each run walks (humanoid22-walk) on flat ground at vx for 3 s plus k / switches of a walk cycle (k = 0 .. switches-1,
so the switch falls at every phase of the stride), then the crouch (humanoid22-crouch) takes over; 9 s in all. Forms:
``restart`` (the crouch reset: its phase clock at 0), ``phase`` (takeover with handover_s = 0: the phase and previous
actions carried on, the crouched reference at once) and ``handover <s>`` (the reference blended from the walk's over
s seconds), as the ``scheduled`` controller switches primitives (``PrimitiveController.takeover``).
"""

from __future__ import annotations

import argparse

import gaitstack
from gaitstack import Controller
from gaitstack.sim.run_loop import run_loop
from gaitstack_primitives.gait_library import find_primitive
from gaitstack_primitives.primitive_controller import PrimitiveController, PrimitiveParams

MANIFEST = """
name = "handover"
seed = 0
[robot]
name = "humanoid22"
[controller]
name = "primitive"
params = {{ name = "humanoid22-walk" }}
[task]
name = "track-velocity"
params = {{ duration = 9.0, stand_time = 0.0, command = [{vx}, 0.0, 0.0] }}
[run]
physics_dt = 0.004
control_dt = 0.02
"""


class SwitchAt(Controller):
    """The walk until ``t_switch`` [s], then the crouch (taking over, or reset when ``handover_s`` is None)."""

    def __init__(self, t_switch: float, handover_s: float | None) -> None:
        self.t_switch, self.handover_s = t_switch, handover_s

    def reset(self, context, state) -> None:
        self.context = context
        self.walk = PrimitiveController(PrimitiveParams(name="humanoid22-walk"))
        self.walk.reset(context, state)
        self.crouch = PrimitiveController(PrimitiveParams(name="humanoid22-crouch", handover_s=self.handover_s or 0.0))
        self.current = self.walk

    def compute(self, state, command):
        if self.current is self.walk and state.t >= self.t_switch:
            if self.handover_s is None:
                self.crouch.reset(self.context, state)
            else:
                self.crouch.takeover(self.walk, self.context, state)
            self.current = self.crouch
        return self.current.compute(state, command)

    def signals(self) -> dict:
        return {}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--switches", type=int, default=12, help="switch times spread over one walk cycle")
    parser.add_argument("--vx", type=float, default=0.5)
    parser.add_argument(
        "--handovers", type=float, nargs="*", default=[1.27, 2.5], help="handover_s values [s] (1.27: one walk cycle)"
    )
    args = parser.parse_args()
    cycle = find_primitive("humanoid22-walk").meta["reference"]["period_s"]  # the walk's reference cycle [s]
    forms: list[tuple[str, float | None]] = [("restart", None), ("phase", 0.0)]
    forms += [(f"handover {h:g} s", h) for h in args.handovers]
    print(f"| crouch takes over by | falls in {args.switches} switches (vx {args.vx} m/s, 9 s) |")
    print("|---|---|")
    for label, handover_s in forms:
        falls = 0
        for k in range(args.switches):
            stack = gaitstack.build(gaitstack.loads_manifest(MANIFEST.format(vx=args.vx)))
            controller = SwitchAt(3.0 + k * cycle / args.switches, handover_s)
            result = run_loop(stack.world, controller, stack.task, physics_dt=0.004, control_dt=0.02)
            falls += bool(result.fell)
        print(f"| {label} | {falls}/{args.switches} |", flush=True)


if __name__ == "__main__":
    main()
