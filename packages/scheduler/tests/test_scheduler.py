"""The switching rule, transitions and heading (no rendering: recorded and synthetic sequences)."""

from __future__ import annotations

import math

import gaitstack
import numpy as np
import pytest
from gaitstack import TerrainEstimate
from gaitstack_scheduler.heading import YawRate, ground_heading, mask_heading
from gaitstack_scheduler.switch_quality import score, synthetic_approach
from gaitstack_scheduler.switching_rule import GaitScheduler, GaitSchedulerParams
from gaitstack_scheduler.transitions import JointTrajectory, smoothness, transition_duration, transition_path

TERRAINS = ("slope", "stairs", "passage")


def see(label, confidence=0.95, distance=0.8):
    return TerrainEstimate(label=label, confidence=confidence, boundary_distance=distance)


def test_the_methods_rule_needs_confidence_frames_and_distance():
    s = GaitScheduler()
    for k in range(5):  # five frames are not "more than five"
        assert s.update(see("stairs"), 0.2 * k) == "walk"
    assert s.update(see("stairs"), 1.0) == "stairs"
    assert s.switches[-1].to_gait == "stairs" and s.switches[-1].boundary_distance == 0.8
    s = GaitScheduler()
    for k in range(10):
        s.update(see("stairs", distance=1.5), 0.2 * k)  # too far
        s.update(see("slope", confidence=0.8), 0.2 * k + 0.1)  # not confident
    assert s.gait == "walk" and not s.switches
    s = GaitScheduler(GaitSchedulerParams(explore=True))
    assert s.update(see("flat", distance=math.inf), 0.0) == "run"


def test_hysteresis_and_dwell_keep_a_terrain_gait_through_stray_frames():
    def on_stairs(params):
        s = GaitScheduler(params)
        for k in range(8):
            s.update(see("stairs"), 0.2 * k)
        s.update(see("flat", distance=math.inf), 1.8)  # one stray frame
        return s.update(see("stairs", distance=0.0), 2.0), len(s.switches)

    assert on_stairs(GaitSchedulerParams()) == ("walk", 2)  # the method leaves the stairs gait on the stairs
    assert on_stairs(GaitSchedulerParams(leave_frames=3)) == ("stairs", 1)
    assert on_stairs(GaitSchedulerParams(min_dwell=1.0)) == ("stairs", 1)


def test_a_gait_set_without_a_terrain_gait_is_refused():
    with pytest.raises(gaitstack.GaitstackError, match="terrain_gaits names no gait for \\['passage'\\]"):
        GaitScheduler(GaitSchedulerParams(terrain_gaits={"flat": "walk", "slope": "slope", "stairs": "stairs"}))


def test_switching_quality_on_sequences_with_and_without_noise():
    """60 approaches per setting (20 per terrain): clean, every approach switches once in time and
    nothing else; with 15 % wrong frames the method makes false switches and hysteresis fewer."""
    rng = np.random.default_rng(0)
    clean = [synthetic_approach(t, rng) for t in TERRAINS for _ in range(20)]
    noisy = [synthetic_approach(t, rng, noise=0.15) for t in TERRAINS for _ in range(20)]
    method = score(lambda: GaitScheduler(), clean)
    assert (method.correct, method.false, method.missed) == (60, 0, 0)
    assert 0.5 < np.median(method.distances) <= 1.05  # switches in the last metre
    method_noisy = score(lambda: GaitScheduler(), noisy)
    hysteresis_noisy = score(lambda: GaitScheduler(GaitSchedulerParams(leave_frames=3, min_dwell=0.6)), noisy)
    assert method_noisy.false > 0
    assert hysteresis_noisy.false < method_noisy.false
    assert hysteresis_noisy.missed <= 2  # wrong frames break the 5-frame streak: some switches come late


def test_transition_paths():
    assert transition_path("walk", "stairs") == ["walk", "stand", "crouch", "stairs"]
    assert transition_path("stairs", "walk") == ["stairs", "crouch", "stand", "walk"]
    assert transition_path("walk", "run") == ["walk", "stand", "run"]
    assert transition_path("slope", "crouch") == ["slope", "crouch", "crouch"]
    with pytest.raises(gaitstack.GaitstackError, match="unknown gait 'hop'"):
        transition_path("walk", "hop")


def test_the_quintic_matches_the_motion_it_interrupts():
    rng = np.random.default_rng(1)
    q0, q1 = rng.uniform(-0.5, 0.5, 6), rng.uniform(-0.5, 0.5, 6)
    v0, a0 = rng.uniform(-2, 2, 6), rng.uniform(-10, 10, 6)
    traj = JointTrajectory(q0, q1, 0.6, "quintic", v0, a0)
    q, v, a = traj.sample(0.0)
    assert np.allclose(q, q0) and np.allclose(v, v0) and np.allclose(a, a0)
    q, v, a = traj.sample(0.6)
    assert np.allclose(q, q1) and np.allclose(v, 0, atol=1e-9) and np.allclose(a, 0, atol=1e-9)


def test_quintic_against_linear_switching_mid_stride():
    """Interrupting a joint moving at 2 rad/s: the linear ramp jumps in velocity (a torque-rate spike
    under PD), the quintic that starts at the current velocity does not."""
    q0, q1, v0 = np.array([0.3, -0.6]), np.array([0.1, -0.2]), np.array([2.0, -1.5])
    kp = np.array([200.0, 200.0])
    T = transition_duration(q1 - q0, v0)
    linear = smoothness(JointTrajectory(q0, q1, T, "linear"), kp, before=v0)
    quintic = smoothness(JointTrajectory(q0, q1, T, "quintic", v0, np.zeros(2)), kp, before=v0)
    assert quintic["peak_torque_rate"] < linear["peak_torque_rate"] / 10
    assert quintic["peak_jerk"] < linear["peak_jerk"] / 10
    assert 0.2 <= T <= 1.5


def test_heading_from_a_mask_and_from_ground_points():
    mask = np.zeros((60, 80), bool)
    for r in range(60):  # a corridor drifting to the right as it recedes (up the image)
        c = 40 + (59 - r) // 3
        mask[r, c - 8 : c + 8] = True
    assert mask_heading(mask) < -0.2  # turn right
    assert mask_heading(mask[:, ::-1]) > 0.2  # mirrored: left
    x = np.linspace(0.5, 4.5, 200)
    points = np.column_stack([x, 0.3 * x, np.zeros_like(x)])
    assert ground_heading(points) == pytest.approx(math.atan(0.3), abs=0.02)
    # open floor near (the field of view bounds it: centred on the camera's axis), the way turning off further out
    near = np.column_stack([np.repeat(np.linspace(0.5, 1.9, 15), 9), np.tile(np.linspace(-1, 1, 9), 15), np.zeros(135)])
    assert ground_heading(np.vstack([near, points[x >= 2.0]])) == pytest.approx(math.atan(0.3), abs=0.02)
    old_band = ground_heading(np.vstack([near, points[x >= 2.0]]), near=0.5, far=3.0)
    assert abs(old_band - math.atan(0.3)) > 0.1  # the step from the open floor's centre onto the way
    assert mask_heading(np.zeros((10, 10), bool)) == 0.0 and ground_heading(np.zeros((0, 3))) == 0.0
    rate = YawRate()
    assert rate.update(0.0, 0.0) == 0.0 and rate.update(0.1, 0.2) == pytest.approx(0.5)


def test_the_scheduler_is_registered():
    spec = gaitstack.get_registry().get("schedulers", "gait-scheduler")
    scheduler = spec.factory(spec.params())
    assert scheduler.update(see("flat", distance=math.inf), 0.0) == "walk"


def test_switches_are_judged_against_the_course():
    from gaitstack_scheduler.course_judge import allowed_gaits, judge_switches

    course = [(2.5, 4.0, "slope"), (5.0, 6.5, "slope"), (8.0, 9.0, "stairs"), (12.2, 12.8, "passage")]
    assert allowed_gaits(0.0, course) == ("walk", "run")
    assert allowed_gaits(1.6, course) == ("slope",)  # 0.9 m before the ramp
    assert allowed_gaits(4.4, course) == ("slope",)  # on the plateau between the two ramps
    assert allowed_gaits(13.05, course) == ("crouch",)  # the rear still under the bar
    switches = [
        (5.0, 2.1, "slope"),  # 0.4 m before the ramp: right
        (20.0, 6.9, "walk"),  # after the ramp down, 1.1 m before the steps: right
        (22.0, 7.7, "slope"),  # nothing of the kind near: false
        (23.0, 7.75, "stairs"),  # 0.25 m before the steps: right
        (40.0, 12.4, "crouch"),  # already under the bar: late, so the passage is missed
    ]
    verdict = judge_switches(switches, course, final_x=14.0)
    assert [s.correct for s in verdict["switches"]] == [True, True, False, True, True]
    assert verdict["false_switches"] == 1
    met = {(f["class"], f["start"]): f for f in verdict["features"]}
    assert met[("slope", 2.5)]["gait"] == "slope" and abs(met[("slope", 2.5)]["before_m"] - 0.4) < 1e-9
    assert met[("slope", 5.0)]["gait"] == "slope"  # kept from the first ramp
    assert abs(met[("stairs", 8.0)]["before_m"] - 0.25) < 1e-9
    assert met[("passage", 12.2)]["gait"] == "stairs" and verdict["missed"] == 1
    short = judge_switches(switches[:1], course, final_x=3.0)  # fell on the ramp
    assert [f["reached"] for f in short["features"]] == [True, False, False, False] and short["missed"] == 0


def test_terrain_ahead_only_keeps_a_terrain_gait_against_a_misread_of_the_terrain_underfoot():
    def run(**options):
        scheduler = GaitScheduler(GaitSchedulerParams(switch_distance=0.5, **options))
        t, gaits = 0.0, []
        for label, boundary in [("stairs", 0.3)] * 8 + [("slope", -0.4)] * 8 + [("slope", 0.3)] * 8:
            t += 0.1  # stairs ahead; on them a "slope" read that starts behind the robot; then a ramp ahead
            gaits.append(scheduler.update(TerrainEstimate(label=label, confidence=0.95, boundary_distance=boundary), t))
        return gaits

    method, ahead = run(), run(ahead_only=("slope",))
    assert method[15] == "slope"  # the method's rule takes the misread for a ramp
    assert ahead[15] == "stairs"  # the misread alone never switches ...
    assert ahead[-1] == "slope"  # ... a ramp that starts ahead does


def test_via_flat_holds_a_terrain_gait_until_flat_ground_ends_it():
    def run(**options):
        scheduler = GaitScheduler(GaitSchedulerParams(switch_distance=0.5, leave_frames=3, **options))
        t, gaits = 0.0, []
        sequence = [("stairs", 0.3)] * 8 + [("slope", 0.3)] * 8 + [("flat", math.inf)] * 4 + [("slope", 0.3)] * 8
        for label, boundary in sequence:  # on the stairs a "slope" misread ahead; then flat; then a real ramp
            t += 0.1
            gaits.append(scheduler.update(TerrainEstimate(label=label, confidence=0.95, boundary_distance=boundary), t))
        return gaits

    ahead, held = run(ahead_only=("slope",)), run(via_flat=("slope",))
    assert ahead[15] == "slope"  # a misread with its boundary ahead passes ahead_only
    assert held[15] == "stairs"  # via_flat holds the stair gait ...
    assert held[19] == "walk"  # ... until flat ground ends it
    assert held[-1] == "slope"  # and a ramp met from the flat gait is switched to


def _gaits(params, sequence):
    scheduler, t, gaits = GaitScheduler(params), 0.0, []
    for label, boundary in sequence:
        t += 0.1
        gaits.append(scheduler.update(TerrainEstimate(label=label, confidence=0.95, boundary_distance=boundary), t))
    return gaits


def test_leave_when_clear_leaves_a_ramps_gait_with_stairs_in_view():
    """Off a ramp with a staircase 1.5 m ahead every frame reads "stairs": under the hysteresis the
    ramp's gait is held onto the stairs; with leave_when_clear the flat run-up counts, the ramp's gait
    is left for the flat gait and the stairs are switched to from it once near."""
    sequence = [("slope", 0.3)] * 8 + [("slope", -1.0)] * 5 + [("stairs", 1.5)] * 6 + [("stairs", 0.3)] * 8
    held = _gaits(GaitSchedulerParams(switch_distance=0.5, leave_frames=4, via_flat=("stairs",)), sequence)
    clear = _gaits(
        GaitSchedulerParams(switch_distance=0.5, leave_frames=4, via_flat=("stairs",), leave_when_clear=True), sequence
    )
    assert held[12] == "slope" and held[18] == "slope" and held[-1] == "slope"
    assert clear[12] == "slope"  # on the ramp
    assert clear[18] == "walk"  # four frames of stairs beyond 0.5 m: the run-up is flat
    assert clear[-1] == "stairs"


def test_enter_ahead_refuses_a_terrain_that_began_behind_a_robot_on_flat_ground():
    sequence = [("slope", -0.05)] * 8 + [("flat", math.inf)] * 3 + [("slope", 0.4)] * 8
    method = _gaits(GaitSchedulerParams(switch_distance=0.5), sequence)
    ahead = _gaits(GaitSchedulerParams(switch_distance=0.5, enter_ahead=True), sequence)
    assert method[7] == "slope"  # the floor misread as a ramp underfoot
    assert ahead[7] == "walk" and ahead[-1] == "slope"  # only the ramp seen ahead


def test_a_window_of_frames_switches_through_flicker_that_restarts_the_consecutive_count():
    """An approach read as stairs with every fourth frame lost (read flat): the method's
    count of consecutive frames never passes five; more than five of the last ten does, and the switch
    is told the latest stairs read's boundary."""
    sequence = [("stairs", 0.45 - 0.02 * k) if k % 4 else ("flat", math.inf) for k in range(16)]
    method = _gaits(GaitSchedulerParams(switch_distance=0.5), sequence)
    windowed = GaitScheduler(GaitSchedulerParams(switch_distance=0.5, window_frames=10))
    gaits = [
        windowed.update(TerrainEstimate(label=lab, confidence=0.95, boundary_distance=b), 0.1 * k)
        for k, (lab, b) in enumerate(sequence)
    ]
    assert set(method) == {"walk"}
    assert gaits[6] == "walk" and gaits[7] == "stairs"  # k = 7: six stairs reads in the last eight frames
    assert windowed.switches[0].boundary_distance == pytest.approx(0.45 - 0.02 * 7)
    with pytest.raises(ValueError, match="window_frames 5 cannot hold more than min_frames 5"):
        GaitSchedulerParams(window_frames=5)
