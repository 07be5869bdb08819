"""Each term against a hand-computed value; shaping leaves the optimal policy unchanged; the table
and the health check."""

from __future__ import annotations

import numpy as np
import pytest
from gaitstack.errors import GaitstackError
from gaitstack_rewards import fitness
from gaitstack_rewards.imitation_terms import ShapingParams, joint_error_potential
from gaitstack_rewards.reward_batch import RewardBatch
from gaitstack_rewards.reward_health import reward_health
from gaitstack_rewards.reward_table import RewardTable


def batch() -> RewardBatch:
    """Two environments with simple numbers."""
    return RewardBatch(
        command=np.array([[1.0, 0.0, 0.0], [0.5, 0.5, 0.0]]),
        base_lin_vel=np.array([[0.5, 0.0, 0.0], [0.5, 0.5, 0.1]]),
        base_ang_vel=np.array([[0.1, 0.2, 0.3], [0.0, 0.0, 0.0]]),
        yaw_error=np.array([0.2, -0.1]),
        rpy=np.array([[0.1, 0.2, 0.0], [0.0, 0.0, 0.0]]),
        tau=np.array([[1.0, 2.0, 2.0], [0.0, 0.0, 0.0]]),
        q=np.array([[0.1, 0.5, -1.0], [0.0, 0.8, -1.6]]),
        q_init=np.array([[0.0, 0.8, -1.6], [0.0, 0.8, -1.6]]),
        qd=np.array([[1.0, 0.0, 0.0], [0.0, 3.0, 4.0]]),
        hip_index=np.array([0]),
        foot_contact=np.array([[True, False], [True, True]]),
        foot_pos=np.array([[[0, 0.1, 0.0], [0, -0.1, 0.15]], [[0, 0.1, 0.02], [0, -0.1, 0.02]]]),
        foot_vel=np.array([[[0.3, 0.4, 0], [1.0, 0.0, 0]], [[0.0, 0.0, 0], [0.0, 0.0, 0]]]),
        action=np.array([[1.0, 1.0, 1.0], [0.0, 0.0, 0.0]]),
        action_prev=np.array([[0.5, 1.0, 1.0], [0.0, 0.0, 0.0]]),
        action_prev2=np.array([[0.5, 1.0, 0.0], [0.0, 0.0, 0.0]]),
        forbidden_contact=np.array([False, True]),
    )


EXPECTED = {  # hand-computed, unweighted
    "lin_vel_xy_tracking": [np.exp(-0.8 * 0.25), 1.0],
    "yaw": [0.04, 0.01],
    "heading_tracking": [np.exp(-0.04 / 0.25), np.exp(-0.01 / 0.25)],
    "ang_vel_z": [0.09, 0.0],
    "ang_vel_xy": [0.05, 0.0],
    "torques": [9.0, 0.0],
    "joint_pos_deviation": [0.01 + 0.09 + 0.36, 0.0],
    "joint_vel": [1.0, 25.0],
    "hip_deviation": [0.01, 0.0],
    "foot_slip": [0.25, 0.0],  # only the first foot is in contact: |(0.3, 0.4)|^2
    "foot_height": [0.01 * np.sqrt(0.5) + 0.0025 * np.sqrt(1.0), 0.0],
    "action_rate": [0.25, 0.0],
    "action_smoothness": [0.25 + 0.0 + 1.0, 0.0],  # a - 2 a' + a'' = (0.5, 0, -1)
    "terminal": [0.0, 1.0],
}


@pytest.mark.parametrize("name", list(EXPECTED))
def test_each_term_against_a_hand_computed_value(name):
    table = RewardTable.from_config({name: 1.0})
    total, parts = table(batch())
    assert np.allclose(parts[name], EXPECTED[name])
    assert np.allclose(total, EXPECTED[name])


def test_tracking_kernel_scale_is_a_parameter():
    # batch(): velocity error 0.5 m/s in env 0, none in env 1
    table = RewardTable.from_config({"lin_vel_xy_tracking": {"params": {"scale": 4.0}}})
    _, parts = table(batch())
    assert np.allclose(parts["lin_vel_xy_tracking"], [10.0 * np.exp(-4.0 * 0.25), 10.0])
    with pytest.raises(GaitstackError, match="rewards.lin_vel_xy_tracking.scale"):
        RewardTable.from_config({"lin_vel_xy_tracking": {"params": {"scale": -1.0}}})


def test_yaw_rate_tracking_follows_the_heading_held_command_when_asked():
    # batch(): yaw rates 0.3 and 0 rad/s at a raw yaw-rate command of 0; the policy was shown 0.3 and -0.5
    b = batch()
    b.held_command = np.array([[1.0, 0.0, 0.3], [0.5, 0.5, -0.5]])
    raw = RewardTable.from_config({"ang_vel_z_tracking": {"weight": 1.0}})(b)[1]["ang_vel_z_tracking"]
    held = RewardTable.from_config({"ang_vel_z_tracking": {"weight": 1.0, "params": {"heading_held": True}}})(b)[1]
    assert np.allclose(raw, [np.exp(-4.0 * 0.09), 1.0])
    assert np.allclose(held["ang_vel_z_tracking"], [1.0, np.exp(-4.0 * 0.25)])
    with pytest.raises(GaitstackError, match="held_command"):  # a batch without it says so
        RewardTable.from_config({"ang_vel_z_tracking": {"params": {"heading_held": True}}})(batch())


def test_default_weights_are_the_issues():
    table = RewardTable.from_config({"lin_vel_xy_tracking": {}, "terminal": {}, "torques": {}})
    assert table.weights == {"lin_vel_xy_tracking": 10.0, "terminal": -200.0, "torques": -1e-4}
    total, parts = table(batch())
    assert np.allclose(total, sum(parts.values()))
    assert parts["terminal"][1] == -200.0


def test_unknown_term_names_the_nearest():
    with pytest.raises(
        GaitstackError, match="unknown reward term 'lin_vel_tracking'.*Did you mean 'lin_vel_xy_tracking'"
    ):
        RewardTable.from_config({"lin_vel_tracking": 1.0})
    with pytest.raises(GaitstackError, match="rewards.imitation_shaping.gamma"):
        RewardTable.from_config({"imitation_shaping": {"params": {"gamma": 2.0}}})


def test_missing_field_is_a_clear_error():
    with pytest.raises(GaitstackError, match="reward term 'torques' needs 'tau'"):
        RewardTable.from_config({"torques": 1.0})(RewardBatch(q=np.zeros((2, 3))))


def test_imitation_terms():
    groups = {"legs": np.array([0, 1]), "arms": np.array([2]), "waist": np.array([], dtype=int)}
    q, q_ref = np.array([[0.1, 0.2, 0.3]]), np.zeros((1, 3))
    p = ShapingParams(l_legs=1.0, l_arms=0.5, gamma=0.9)
    phi = joint_error_potential(q, q_ref, groups, p)
    assert np.allclose(phi, 0.01 + 0.04 + 0.5 * 0.09)
    table = RewardTable.from_config(
        {
            "imitation_tracking": {"params": {"l_arms": 0.5}},
            "imitation_shaping": {"params": {"l_arms": 0.5, "gamma": 0.9}},
        }
    )
    # one step from the error q onto the reference: tracking pays 1, shaping pays Phi(s) - gamma * 0
    onto = RewardBatch(q=np.zeros((1, 3)), q_ref=q_ref, q_prev=q, q_ref_prev=q_ref, groups=groups)
    _, parts = table(onto)
    assert np.allclose(parts["imitation_tracking"], 1.0)
    assert np.allclose(parts["imitation_shaping"], phi)  # moving onto the reference is rewarded
    # and off it: tracking exp(-Phi), shaping 0 - gamma Phi(s')
    off = RewardBatch(q=q, q_ref=q_ref, q_prev=np.zeros((1, 3)), q_ref_prev=q_ref, groups=groups)
    _, parts = table(off)
    assert np.allclose(parts["imitation_tracking"], np.exp(-phi))
    assert np.allclose(parts["imitation_shaping"], -0.9 * phi)


def test_potential_based_shaping_leaves_the_optimal_policy_unchanged():
    """Value iteration on random finite MDPs with and without F = gamma psi(s') - psi(s)."""
    rng = np.random.default_rng(0)
    for _ in range(20):
        n_s, n_a, gamma = 12, 4, 0.95
        p = rng.random((n_s, n_a, n_s))
        p /= p.sum(axis=2, keepdims=True)
        r = rng.normal(size=(n_s, n_a, n_s))
        psi = rng.normal(scale=5.0, size=n_s)
        shaped = r + gamma * psi[None, None, :] - psi[:, None, None]

        def greedy(reward, p=p, gamma=gamma, n_s=n_s):
            v = np.zeros(n_s)
            for _ in range(2000):
                q = np.einsum("sat,sat->sa", p, reward + gamma * v[None, None, :])
                v = q.max(axis=1)
            return q.argmax(axis=1), q

        pi_a, q_a = greedy(r)
        pi_b, q_b = greedy(shaped)
        assert (pi_a == pi_b).all()
        assert np.allclose(q_b, q_a - psi[:, None], atol=1e-6)  # Q shifts by -psi(s), nothing else


def test_fitness_functions():
    t = np.linspace(0, 2, 21)
    pos = np.stack([0.5 * t, 0.1 * np.ones_like(t) * (t > 1), np.full_like(t, 0.3)], axis=1)
    vel = np.gradient(pos, 0.1, axis=0)
    d = fitness.distance_minus_deviation(pos, w_y=2.0, w_z=1.0)
    assert d == pytest.approx(1.0 - 2.0 * 0.1 * (t > 1).mean())
    assert fitness.distance_minus_deviation(pos, fell=True) == -100.0
    assert fitness.distance_over_time(pos, vel, 0.1, w_velocity_change=0.0) == pytest.approx(
        0.5 - np.mean((0.1 * (t > 1)) ** 2)
    )
    rpy = np.zeros((21, 3))
    rpy[:, 0] = 0.1
    assert fitness.orientation_penalized(pos, rpy, w_orientation=10.0) == pytest.approx(1.0 - 0.1)
    power = fitness.mechanical_power(np.array([[2.0, -1.0]]), np.array([[3.0, 4.0]]))
    assert power[0] == pytest.approx(10.0)
    assert fitness.specific_resistance(98.1, 10.0, 0.5) == pytest.approx(2.0)
    assert fitness.speed_weighted_resistance(98.1, 10.0, 0.5) == pytest.approx(8.0)
    assert fitness.specific_resistance(10.0, 10.0, 0.0) == float("inf")


def test_reward_health_warns_about_a_survival_reward():
    rng = np.random.default_rng(0)
    table = RewardTable.from_config({"lin_vel_xy_tracking": 10.0, "torques": -1e-4, "terminal": -200.0})

    def rollout(n):
        return [
            RewardBatch(
                command=np.zeros((8, 3)),
                base_lin_vel=rng.normal(0, 0.01, (8, 3)),
                tau=rng.normal(0, 1, (8, 12)),
                forbidden_contact=np.zeros(8, bool),
            )
            for _ in range(n)
        ]

    report = reward_health(table, {"zero": rollout(5), "random": rollout(5)})
    assert report.positive_share["zero"] == 1.0 and not report.healthy
    assert any("over 95 %" in w for w in report.warnings)
    assert any("'terminal' is zero" in w for w in report.warnings)
