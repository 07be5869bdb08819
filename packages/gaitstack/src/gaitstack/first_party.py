"""Which first-party distribution provides which component, so that a manifest naming a component of
a package that is not installed (or disabled, or failed to load) is told which one, and how to get
it. A test keeps this table equal to what the installed packages register.
"""

from __future__ import annotations

FIRST_PARTY: dict[str, dict[str, str]] = {
    "robots": {
        name: "gaitstack-robots" for name in ("a1", "aliengo", "biped", "humanoid22", "quadruped-ctrnn", "rhex")
    },
    "terrains": {
        "occupancy-map": "gaitstack-planner-rrt",
        "fire-scene": "gaitstack-scheduler",
        "curriculum-grid": "gaitstack-primitives",
    },
    "controllers": {
        "convex-mpc": "gaitstack-mpc",
        "ctrnn-oscillator": "gaitstack-evo",
        "rhex-clock": "gaitstack-evo",
        "primitive": "gaitstack-primitives",
        "scheduled": "gaitstack-scheduler",
        "tvae-decoder": "gaitstack-tvae",
        "latent-policy": "gaitstack-tvae",
    },
    "tasks": {
        "evolve-gait": "gaitstack-evo",
        "tune-gait": "gaitstack-evo",
        "walk-forward": "gaitstack-evo",
        "navigate": "gaitstack-planner-rrt",
        "train-primitive": "gaitstack-primitives",
        "perceive-course": "gaitstack-perception",
        "tvae-dataset": "gaitstack-tvae",
        "tvae-train": "gaitstack-tvae",
        "tvae-latent-ppo": "gaitstack-tvae",
        "tvae-student": "gaitstack-tvae",
    },
    "gaits": {name: "gaitstack-mpc" for name in ("bound", "crawl", "gallop", "pace", "stand", "trot")},
    "planners": {
        name: "gaitstack-planner-rrt"
        for name in ("rrt", "rrt-connect", "rrt-star", "ompl-rrt-connect", "ompl-rrt", "ompl-rrt-star", "ompl-prm")
    },
    "followers": {"dwa": "gaitstack-planner-rrt"},
    "retargeters": {"ik": "gaitstack-retarget", "joint-map": "gaitstack-retarget"},
    "reward_machines": {name: "gaitstack-reward-machines" for name in ("bound", "pace", "trot")},
    "optimizers": {name: "gaitstack-evo" for name in ("cma-es", "ga", "nelder-mead", "random-search")},
    "perceptors": {"depth-geometry": "gaitstack-perception", "segmenter": "gaitstack-perception"},
    "schedulers": {"gait-scheduler": "gaitstack-scheduler"},
    "sensors": {
        "lidar-2d": "gaitstack-localization",
        "depth-rays": "gaitstack-tvae",
        "terrain-lidar": "gaitstack-tvae",
    },
    "localizers": {"amcl": "gaitstack-localization"},
}
"""kind -> {component name -> distribution}; reward terms are many and come with gaitstack-rewards."""


def first_party_provider(kind: str, name: str) -> str | None:
    if kind == "reward_terms":
        return "gaitstack-rewards"
    return FIRST_PARTY.get(kind, {}).get(name)
