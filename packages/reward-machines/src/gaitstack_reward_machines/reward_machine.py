"""Reward machines: states U, initial u0, accepting F, transitions delta_u and rewards delta_r over
propositions from foot contacts, compiled into vectorised tables.

File (TOML)::

    name = "trot"
    propositions = ["FR", "FL", "RR", "RL"]      # contact of each foot, robot.toml foot order
    states = ["diagonal_a", "diagonal_b"]
    initial = "diagonal_a"
    accepting = []
    [[transitions]]
    from = "diagonal_a"
    to = "diagonal_b"
    when = "FL and RR and not FR and not RL"    # Python boolean syntax over the propositions
    reward = 1.0

A valuation is the bit vector of the propositions (index v = sum_p 2^p [p true]); compilation
evaluates every condition on all 2^P valuations once, giving ``next_state`` (U, 2^P) and ``reward``
(U, 2^P) tables (no listed transition: stay, reward 0). A step of a batch is two gathers.

Dwell: a transition pays only after ``min_dwell`` steps in the state it leaves (default 10); the
machine still moves. Reward modes: ``bonus`` pays ``bonus`` (default 400) times the transition's
reward; ``potential`` pays ``gamma V(u') - V(u)`` plus the transition's reward, with V the machine's
values from value iteration (potential-based, so the optimal policy is unchanged, and returns stay
well scaled for PPO).
"""

from __future__ import annotations

import ast
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from gaitstack import GaitstackError
from pydantic import BaseModel, ConfigDict, Field, ValidationError


class TransitionEntry(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)
    from_: str = Field(..., alias="from")
    to: str
    when: str
    reward: float = 1.0


class MachineFile(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str
    description: str = ""
    propositions: list[str]
    states: list[str]
    initial: str
    accepting: list[str] = []
    transitions: list[TransitionEntry]


def _evaluate(node: ast.AST, values: dict[str, bool], where: str) -> bool:
    if isinstance(node, ast.Expression):
        return _evaluate(node.body, values, where)
    if isinstance(node, ast.BoolOp):
        results = [_evaluate(v, values, where) for v in node.values]
        return all(results) if isinstance(node.op, ast.And) else any(results)
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
        return not _evaluate(node.operand, values, where)
    if isinstance(node, ast.Name):
        if node.id not in values:
            raise GaitstackError(f"unknown proposition '{node.id}'", where=where, choices=values, got=node.id)
        return values[node.id]
    if isinstance(node, ast.Constant) and isinstance(node.value, bool):
        return node.value
    raise GaitstackError(
        f"unsupported expression '{ast.unparse(node)}'",
        where=where,
        fix="Use proposition names with and, or, not and parentheses",
    )


@dataclass(frozen=True)
class RewardMachine:
    name: str
    propositions: tuple[str, ...]
    states: tuple[str, ...]
    initial: int
    accepting: frozenset[int]
    next_state: np.ndarray  # (U, 2^P) int
    reward: np.ndarray  # (U, 2^P) float
    source: str = ""

    @classmethod
    def from_file(cls, path: Path | str) -> RewardMachine:
        path = Path(path)
        if not path.is_file():
            raise GaitstackError(f"reward machine file '{path}' does not exist", where="reward machine")
        try:
            spec = MachineFile.model_validate(tomllib.loads(path.read_text()))
        except tomllib.TOMLDecodeError as exc:
            raise GaitstackError(f"malformed TOML: {exc}", where=str(path)) from None
        except ValidationError as exc:
            err = exc.errors()[0]
            raise GaitstackError(err["msg"], where=f"{path}: {'.'.join(str(p) for p in err['loc'])}") from None
        return cls.from_spec(spec, str(path))

    @classmethod
    def from_spec(cls, spec: MachineFile, source: str = "") -> RewardMachine:
        states = tuple(spec.states)
        props = tuple(spec.propositions)
        if len(props) > 12:
            raise GaitstackError(
                f"{len(props)} propositions: the tables would have 2^{len(props)} columns",
                where=f"{source}: propositions",
                fix="Use at most 12",
            )

        def state(name: str, where: str) -> int:
            if name not in states:
                raise GaitstackError(f"unknown state '{name}'", where=where, choices=states, got=name)
            return states.index(name)

        initial = state(spec.initial, f"{source}: initial")
        accepting = frozenset(state(s, f"{source}: accepting") for s in spec.accepting)
        n_val = 2 ** len(props)
        next_state = np.tile(np.arange(len(states))[:, None], (1, n_val))
        reward = np.zeros((len(states), n_val))
        claimed = np.zeros((len(states), n_val), dtype=bool)
        valuations = [{p: bool((v >> i) & 1) for i, p in enumerate(props)} for v in range(n_val)]
        for k, t in enumerate(spec.transitions):
            where = f"{source}: transitions[{k}]"
            u, u2 = state(t.from_, f"{where}.from"), state(t.to, f"{where}.to")
            try:
                tree = ast.parse(t.when, mode="eval")
            except SyntaxError:
                raise GaitstackError(f"cannot parse condition '{t.when}'", where=f"{where}.when") from None
            for v, values in enumerate(valuations):
                if _evaluate(tree, values, f"{where}.when"):
                    if claimed[u, v] and next_state[u, v] != u2:
                        raise GaitstackError(
                            f"condition overlaps an earlier transition out of '{t.from_}'",
                            where=f"{where}.when",
                            fix="Make the conditions out of a state exclusive",
                        )
                    next_state[u, v], reward[u, v], claimed[u, v] = u2, t.reward, True
        return cls(spec.name, props, states, initial, accepting, next_state, reward, source)

    def valuation(self, contacts: np.ndarray) -> np.ndarray:
        """Valuation indices (B,) of propositions (B, P) bool."""
        return (np.asarray(contacts, dtype=np.int64) << np.arange(len(self.propositions))).sum(axis=-1)

    def values(self, gamma: float = 0.99, iterations: int = 500) -> np.ndarray:
        """V (U,): value iteration on the machine, V(u) = max_v [delta_r(u, v) + gamma V(delta_u(u, v))],
        accepting states absorbing with V = 0."""
        v = np.zeros(len(self.states))
        for _ in range(iterations):
            q = self.reward + gamma * v[self.next_state]
            v_new = q.max(axis=1)
            for a in self.accepting:
                v_new[a] = 0.0
            v = v_new
        return v


@dataclass
class MachineBatchState:
    state: np.ndarray  # (B,) int
    dwell: np.ndarray  # (B,) int, steps in the current state


class VectorRewardMachine:
    """Steps a reward machine over a batch of environments.

    A batch of one (a single Gymnasium environment, the ``primitive`` controller) takes a scalar
    path with the same results: numpy's per-call overhead on (1,)-arrays made the layer cost 18% of
    an aliengo control step there, against 0.4% per environment at B = 64.
    """

    def __init__(
        self,
        machine: RewardMachine,
        batch: int,
        *,
        min_dwell: int = 10,
        mode: Literal["bonus", "potential"] = "bonus",
        bonus: float = 400.0,
        gamma: float = 0.99,
    ) -> None:
        if mode not in ("bonus", "potential"):
            raise GaitstackError(
                f"unknown reward mode '{mode}'", where="reward machine mode", choices=("bonus", "potential"), got=mode
            )
        self.machine, self.min_dwell, self.mode, self.bonus, self.gamma = machine, min_dwell, mode, bonus, gamma
        self._values = machine.values(gamma) if mode == "potential" else None
        self.s = MachineBatchState(np.full(batch, machine.initial), np.zeros(batch, dtype=np.int64))
        self._one_hot = np.eye(len(machine.states))
        # scalar path (B = 1): the tables as nested Python lists
        self._next_list = machine.next_state.tolist()
        self._reward_list = machine.reward.tolist()
        self._value_list = self._values.tolist() if self._values is not None else None

    def reset(self, mask: np.ndarray | None = None) -> None:
        mask = np.ones(len(self.s.state), bool) if mask is None else mask
        self.s.state[mask] = self.machine.initial
        self.s.dwell[mask] = 0

    def step(self, contacts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance with propositions (B, P) bool; returns (reward (B,), transitioned (B,) bool)."""
        if len(self.s.state) == 1:
            return self._step_one(contacts)
        m = self.machine
        v = m.valuation(contacts)
        u = self.s.state
        u_next = m.next_state[u, v]
        moved = u_next != u
        paid = moved & (self.s.dwell >= self.min_dwell)
        if self.mode == "bonus":
            reward = np.where(paid, self.bonus * m.reward[u, v], 0.0)
        else:
            shaping = self.gamma * self._values[u_next] - self._values[u]
            reward = np.where(moved, shaping, 0.0) + np.where(paid, m.reward[u, v], 0.0)
        self.s.dwell = np.where(moved, 0, self.s.dwell + 1)
        self.s.state = u_next
        return reward, moved

    def _step_one(self, contacts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        v = 0
        for bit, on in enumerate(np.asarray(contacts).reshape(-1).tolist()):
            if on:
                v |= 1 << bit
        u, dwell = int(self.s.state[0]), int(self.s.dwell[0])
        u_next = self._next_list[u][v]
        moved = u_next != u
        paid = moved and dwell >= self.min_dwell
        if self.mode == "bonus":
            reward = self.bonus * self._reward_list[u][v] if paid else 0.0
        else:
            reward = (self.gamma * self._value_list[u_next] - self._value_list[u]) if moved else 0.0
            reward += self._reward_list[u][v] if paid else 0.0
        self.s.dwell[0] = 0 if moved else dwell + 1
        self.s.state[0] = u_next
        return np.array([reward]), np.array([moved])

    def observation(self) -> np.ndarray:
        """(B, U + 1): one-hot machine state and the dwell counter scaled by min_dwell (clipped at 1)."""
        if len(self.s.state) == 1:
            out = np.zeros((1, len(self._one_hot) + 1))
            out[0, int(self.s.state[0])] = 1.0
            out[0, -1] = min(int(self.s.dwell[0]) / max(self.min_dwell, 1), 1.0)
            return out
        one_hot = self._one_hot[self.s.state]
        dwell = np.minimum(self.s.dwell / max(self.min_dwell, 1), 1.0)[:, None]
        return np.concatenate([one_hot, dwell], axis=1)
