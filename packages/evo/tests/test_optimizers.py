from __future__ import annotations

import numpy as np
import pytest
from gaitstack.errors import GaitstackError
from gaitstack.registry import get_registry
from gaitstack_evo.bounds import Bounds
from gaitstack_evo.optimize_loop import optimize


def rosenbrock(x: np.ndarray) -> float:
    return float(np.sum(100.0 * (x[1:] - x[:-1] ** 2) ** 2 + (1 - x[:-1]) ** 2))


def make(name: str, dim: int, seed: int = 0, **params):
    spec = get_registry().get("optimizers", name)
    return spec.factory(
        spec.params.model_validate(params), Bounds.of([-2.0] * dim, [2.0] * dim), np.random.default_rng(seed)
    )


@pytest.mark.parametrize(
    "name,budget,tolerance",
    [
        ("cma-es", 3000, 1e-6),
        ("nelder-mead", 2000, 1e-5),
        ("ga", 6000, 0.05),
        ("random-search", 4000, 1.0),
    ],
)
def test_each_optimiser_minimises_rosenbrock(name, budget, tolerance):
    opt = make(name, 2, popsize=40) if name in ("ga", "random-search") else make(name, 2)
    result = optimize(opt, rosenbrock, budget)
    assert result.evaluations <= budget
    assert result.best_cost < tolerance, (name, result.best_cost, result.best_x)
    assert result.history == sorted(result.history, reverse=True)  # the best only improves


@pytest.mark.parametrize("name", ["cma-es", "nelder-mead", "ga"])
def test_noisy_sphere(name):
    rng = np.random.default_rng(7)

    def noisy(x):
        return float(np.sum((x - 0.5) ** 2) + rng.normal(0, 0.01))

    extra = {"reevaluate_every": 5} if name == "nelder-mead" else {}
    result = optimize(make(name, 4, **extra), noisy, 1500)
    assert np.linalg.norm(result.best_x - 0.5) < 0.25


@pytest.mark.parametrize("name", ["cma-es", "nelder-mead", "ga", "random-search"])
def test_same_seed_same_result(name):
    a = optimize(make(name, 3, seed=11), rosenbrock, 300)
    b = optimize(make(name, 3, seed=11), rosenbrock, 300)
    assert np.array_equal(a.best_x, b.best_x) and a.best_cost == b.best_cost


def test_bad_bounds_and_genotypes():
    with pytest.raises(GaitstackError, match=r"bounds\[1\]: lower > upper for gene 1"):
        Bounds.of([0.0, 1.0], [1.0, 0.5])
    with pytest.raises(GaitstackError, match="genotype of length 2, the search space has 3 genes"):
        Bounds.of([0.0] * 3, [1.0] * 3).check(np.zeros(2))
    with pytest.raises(GaitstackError, match="x0"):
        make("nelder-mead", 3, x0=[0.0, 0.0])


def test_cma_es_budget_ending_inside_a_generation():
    """A budget of fewer trials than one CMA-ES generation (or ending inside one) is spent and
    recorded; pycma is told whole generations only (it refuses a population of 2)."""
    opt = make("cma-es", 8)
    assert opt.es.popsize > 2
    result = optimize(opt, rosenbrock, 2)
    assert result.evaluations == 2 and np.isfinite(result.best_cost)
    result = optimize(make("cma-es", 8), rosenbrock, 25)  # 2 generations of 10, then 5
    assert result.evaluations == 25
