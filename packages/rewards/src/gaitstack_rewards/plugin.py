"""Registers the reward terms of gaitstack-rewards."""

from __future__ import annotations

from functools import partial

import gaitstack
from gaitstack import NoParams

from gaitstack_rewards import imitation_terms as im
from gaitstack_rewards.locomotion_terms import LOCOMOTION_TERMS


@gaitstack.hookimpl
def gaitstack_reward_terms():
    for name, (fn, weight, summary, params) in LOCOMOTION_TERMS.items():
        yield gaitstack.RewardTermSpec(
            name,
            f"{summary}; default weight {weight:g}",
            factory=lambda p, _f=fn: partial(_f, **p.model_dump()),
            params=params,
            default_weight=weight,
        )
    yield gaitstack.RewardTermSpec(
        "imitation_tracking",
        "exp(-Phi), Phi the weighted joint-error potential",
        im.make_tracking,
        im.PotentialParams,
        default_weight=1.0,
    )
    yield gaitstack.RewardTermSpec(
        "imitation_shaping",
        "Phi(s) - gamma Phi(s'): potential-based progress reward",
        im.make_shaping,
        im.ShapingParams,
        default_weight=1.0,
    )
    yield gaitstack.RewardTermSpec(
        "leg_distance",
        "-(max(0, d_min - lateral foot distance))^2",
        im.make_leg_distance,
        im.LegDistanceParams,
        default_weight=1.0,
    )
    yield gaitstack.RewardTermSpec(
        "gait_phase",
        "share of feet whose contact matches the reference",
        lambda p: im.gait_phase,
        NoParams,
        default_weight=1.0,
    )
    yield gaitstack.RewardTermSpec(
        "imitation_velocity", "exp(-|v - v_ref|^2 / sigma^2)", im.make_velocity, im.SigmaParams, default_weight=1.0
    )
    yield gaitstack.RewardTermSpec(
        "base_stability", "exp(-(roll^2 + pitch^2) / sigma^2)", im.make_stability, im.SigmaParams, default_weight=1.0
    )
