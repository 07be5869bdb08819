"""Reward-health check: does the reward make sense before hours of training are spent on it?

Given batches recorded under a zero-action and a random policy (any rollout code), report per policy
the share of steps with positive total reward and each weighted term's mean magnitude, and warn when

* the total is positive on almost no step (< 5 %) or almost every step (> 95 %) under both policies
  (no signal to climb, or a reward for merely surviving);
* one term carries more than 90 % of the summed magnitudes (the others are noise);
* a term is identically zero under both policies (it never fires: wrong field or weight);
* the terminal penalty fires on more than half of the steps.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gaitstack_rewards.reward_batch import RewardBatch
from gaitstack_rewards.reward_table import RewardTable


@dataclass
class HealthReport:
    positive_share: dict[str, float]
    term_magnitude: dict[str, dict[str, float]]
    warnings: list[str] = field(default_factory=list)

    @property
    def healthy(self) -> bool:
        return not self.warnings


def reward_health(table: RewardTable, rollouts: dict[str, list[RewardBatch]]) -> HealthReport:
    positive, magnitude = {}, {}
    for policy, batches in rollouts.items():
        totals, parts = [], {name: [] for name in table.terms}
        for batch in batches:
            total, terms = table(batch)
            totals.append(total)
            for name, value in terms.items():
                parts[name].append(np.abs(value))
        positive[policy] = float((np.concatenate(totals) > 0).mean())
        magnitude[policy] = {name: float(np.concatenate(v).mean()) for name, v in parts.items()}
    report = HealthReport(positive, magnitude)
    shares = list(positive.values())
    if shares and max(shares) < 0.05:
        report.warnings.append(f"total reward is positive on under 5 % of steps for every policy ({positive})")
    if shares and min(shares) > 0.95:
        report.warnings.append(f"total reward is positive on over 95 % of steps even for trivial policies ({positive})")
    for policy, mags in magnitude.items():
        total = sum(mags.values())
        for name, value in mags.items():
            if total > 0 and value / total > 0.9 and len(mags) > 1:
                report.warnings.append(f"'{name}' carries {100 * value / total:.0f} % of the reward under '{policy}'")
    for name in table.terms:
        if all(magnitude[p][name] == 0.0 for p in magnitude):
            report.warnings.append(f"'{name}' is zero under every policy: does it read the right field?")
    if "terminal" in table.terms:
        for policy, batches in rollouts.items():
            fired = np.mean([np.mean(b.forbidden_contact) for b in batches if b.forbidden_contact is not None] or [0])
            if fired > 0.5:
                report.warnings.append(f"the terminal penalty fires on {100 * fired:.0f} % of steps under '{policy}'")
    return report
