from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gaitstack.errors import GaitstackError
from gaitstack.registry import get_registry
from gaitstack_reward_machines.gym_wrapper import RewardMachineWrapper
from gaitstack_reward_machines.reward_machine import RewardMachine, VectorRewardMachine
from gymnasium.utils.env_checker import check_env

A = [True, False, False, True]  # FR + RL down: diagonal a
B = [False, True, True, False]  # FL + RR down: diagonal b
ALL = [True, True, True, True]


def trot() -> RewardMachine:
    spec = get_registry().get("reward_machines", "trot")
    return spec.factory(spec.params())


def test_builtin_machines_registered():
    assert {"trot", "bound", "pace"} <= set(get_registry().specs("reward_machines"))


def test_transitions_and_dwell_on_a_scripted_sequence():
    rm = VectorRewardMachine(trot(), 1, min_dwell=2, bonus=400.0)
    script = [ALL, B, A, A, A, B, B, B, B, A]
    # dwell = steps spent in the state since entering it. 0: all feet down, stay (dwell 1);
    # 1: a->b with dwell 1 < 2 (moves, no pay); 2: b->a with dwell 0 (no pay); 3, 4: dwell 1, 2 in a;
    # 5: a->b with dwell 2 (pays); 6-8: dwell 1..3 in b; 9: b->a (pays)
    rewards, states = [], []
    for contacts in script:
        r, _ = rm.step(np.array([contacts]))
        rewards.append(float(r[0]))
        states.append(trot().states[rm.s.state[0]])
    assert states == [
        "diagonal_a",
        "diagonal_b",
        "diagonal_a",
        "diagonal_a",
        "diagonal_a",
        "diagonal_b",
        "diagonal_b",
        "diagonal_b",
        "diagonal_b",
        "diagonal_a",
    ]
    assert rewards == [0, 0, 0, 0, 0, 400.0, 0, 0, 0, 400.0]


@pytest.mark.parametrize("mode", ["bonus", "potential"])
def test_vectorised_equals_one_by_one(mode):
    # a batch of one takes the scalar path: rewards, transitions and observations must agree
    rng = np.random.default_rng(0)
    contacts = rng.random((200, 64, 4)) < 0.5
    batch = VectorRewardMachine(trot(), 64, min_dwell=2, mode=mode)
    singles = [VectorRewardMachine(trot(), 1, min_dwell=2, mode=mode) for _ in range(64)]
    moves = 0
    for step in contacts:
        r, moved = batch.step(step)
        out = [s.step(step[i : i + 1]) for i, s in enumerate(singles)]
        assert np.allclose(r, [o[0][0] for o in out])
        assert np.array_equal(moved, [o[1][0] for o in out])
        assert np.allclose(batch.observation(), np.concatenate([s.observation() for s in singles]))
        moves += int(moved.sum())
    assert moves > 0


def test_potential_mode_pays_shaping():
    machine = trot()
    values = machine.values(0.9)
    assert values[0] == pytest.approx(values[1])  # a symmetric cycle
    rm = VectorRewardMachine(machine, 1, min_dwell=0, mode="potential", gamma=0.9)
    r, moved = rm.step(np.array([B]))
    assert moved[0] and r[0] == pytest.approx(0.9 * values[1] - values[0] + 1.0)


class ContactEnv(gym.Env):
    """A toy env whose action picks which diagonal touches down."""

    observation_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
    action_space = gym.spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._t = 0
        return np.zeros(2, np.float32), {"foot_contact": np.array(ALL)}

    def step(self, action):
        self._t += 1
        contact = np.array(A if action == 0 else B)
        return np.zeros(2, np.float32), 0.0, False, self._t >= 50, {"foot_contact": contact}


def test_gym_wrapper_passes_check_env_and_rewards_the_pattern():
    env = RewardMachineWrapper(ContactEnv(), trot(), min_dwell=2, bonus=1.0)
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert obs.shape == (2 + 2 + 1,) and info["rm_state"] == "diagonal_a"
    total = 0.0
    for t in range(40):
        obs, r, *_ = env.step((t // 3) % 2 == 0 and 1 or 0)  # switch diagonals every 3 steps
        total += r
    assert total > 5


def test_bad_machine_files(tmp_path):
    good = tmp_path / "m.toml"
    base = 'name = "m"\npropositions = ["FR", "FL"]\nstates = ["a", "b"]\ninitial = "a"\n'
    good.write_text(base + '[[transitions]]\nfrom = "a"\nto = "b"\nwhen = "FR and not FL"\n')
    assert RewardMachine.from_file(good).next_state.shape == (2, 4)
    cases = {
        'when = "FR and not FX"': "unknown proposition 'FX'.*Did you mean 'FR'",
        'when = "FR &&& FL"': "cannot parse condition",
    }
    for when, pattern in cases.items():
        bad = tmp_path / "bad.toml"
        bad.write_text(base + f'[[transitions]]\nfrom = "a"\nto = "b"\n{when}\n')
        with pytest.raises(GaitstackError, match=pattern):
            RewardMachine.from_file(bad)
    bad = tmp_path / "bad2.toml"
    bad.write_text(
        base.replace('initial = "a"', 'initial = "c"') + '[[transitions]]\nfrom = "a"\nto = "b"\nwhen = "FR"\n'
    )
    with pytest.raises(GaitstackError, match="unknown state 'c'"):
        RewardMachine.from_file(bad)
    with pytest.raises(GaitstackError, match="unknown reward mode"):
        VectorRewardMachine(RewardMachine.from_file(good), 1, mode="fancy")
