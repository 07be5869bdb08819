"""Derivative-free optimisers behind one ask/tell interface; every one minimises.

``ask() -> (k, d)`` candidates; ``tell(candidates, costs (k,))``; ``best_x``, ``best_cost``, ``done``.
All are seeded through the ``numpy.random.Generator`` they are given.

* :class:`RandomSearch` — uniform samples in the bounds.
* :class:`GeneticAlgorithm` — elitism, tournament selection, uniform crossover, Gaussian mutation
  (sigma a fraction of each gene's range), gene bounds by clipping.
* :class:`CMAES` — pycma's CMA-ES (bounds through its boundary handler).
* :class:`NelderMead` — scipy's Nelder-Mead (bounds, explicit initial simplex) run in a worker thread
  and driven one evaluation at a time: scipy only offers a callback-driven minimiser, and this
  adapter turns it into ask/tell without re-implementing the algorithm. Optionally every
  ``reevaluate_every`` evaluations the best point so far is evaluated again and the two costs
  averaged (noisy trials).
"""

from __future__ import annotations

import queue
import threading

import numpy as np
from gaitstack import Params
from pydantic import Field

from gaitstack_evo.bounds import Bounds


class _Base:
    def __init__(self, bounds: Bounds, rng: np.random.Generator) -> None:
        self.bounds, self.rng = bounds, rng
        self.best_x: np.ndarray | None = None
        self.best_cost = np.inf
        self.evaluations = 0

    def _record(self, xs: np.ndarray, costs: np.ndarray) -> None:
        costs = np.asarray(costs, dtype=float)
        self.evaluations += len(costs)
        i = int(np.argmin(costs))
        if costs[i] < self.best_cost:
            self.best_cost, self.best_x = float(costs[i]), np.array(xs[i], dtype=float)

    @property
    def done(self) -> bool:
        return False


class RandomSearchParams(Params):
    popsize: int = Field(10, ge=1, description="candidates per ask")


class RandomSearch(_Base):
    def __init__(self, params: RandomSearchParams, bounds: Bounds, rng: np.random.Generator) -> None:
        super().__init__(bounds, rng)
        self.p = params

    def ask(self) -> np.ndarray:
        return self.rng.uniform(self.bounds.lower, self.bounds.upper, (self.p.popsize, self.bounds.dim))

    def tell(self, xs: np.ndarray, costs: np.ndarray) -> None:
        self._record(xs, costs)


class GAParams(Params):
    popsize: int = Field(30, ge=4, description="population size")
    elites: int = Field(2, ge=0, description="best individuals copied unchanged")
    tournament: int = Field(3, ge=2, description="tournament size of selection")
    crossover: float = Field(0.7, ge=0, le=1, description="probability of uniform crossover per child")
    mutation: float = Field(0.1, ge=0, description="Gaussian mutation sigma, fraction of each gene's range")
    mutation_rate: float = Field(0.3, ge=0, le=1, description="probability that a gene mutates")
    init_sigma: float | None = Field(None, gt=0, description="if set, initial genes ~ N(0, init_sigma^2) clipped")


class GeneticAlgorithm(_Base):
    def __init__(self, params: GAParams, bounds: Bounds, rng: np.random.Generator) -> None:
        super().__init__(bounds, rng)
        self.p = params
        lo, hi, n = bounds.lower, bounds.upper, params.popsize
        if params.init_sigma is not None:
            self.population = bounds.clip(rng.normal(0.0, params.init_sigma, (n, bounds.dim)))
        else:
            self.population = rng.uniform(lo, hi, (n, bounds.dim))
        self.costs: np.ndarray | None = None

    def ask(self) -> np.ndarray:
        if self.costs is None:
            return self.population.copy()
        p, rng, n = self.p, self.rng, self.p.popsize
        order = np.argsort(self.costs)
        children = [self.population[i].copy() for i in order[: p.elites]]

        def pick() -> np.ndarray:
            idx = rng.integers(0, n, p.tournament)
            return self.population[idx[np.argmin(self.costs[idx])]]

        while len(children) < n:
            a, b = pick(), pick()
            child = np.where(rng.random(a.shape) < 0.5, a, b) if rng.random() < p.crossover else a.copy()
            mutate = rng.random(child.shape) < p.mutation_rate
            child = child + mutate * rng.normal(0.0, p.mutation * self.bounds.span)
            children.append(self.bounds.clip(child))
        return np.array(children)

    def tell(self, xs: np.ndarray, costs: np.ndarray) -> None:
        self._record(xs, costs)
        self.population, self.costs = np.array(xs, dtype=float), np.asarray(costs, dtype=float)


class CMAESParams(Params):
    popsize: int | None = Field(None, ge=2, description="lambda; default pycma's 4 + 3 ln d")
    sigma0: float = Field(0.3, gt=0, description="initial step, fraction of the mean gene range")
    x0: list[float] | None = Field(None, description="initial mean; default the centre of the bounds")


class CMAES(_Base):
    def __init__(self, params: CMAESParams, bounds: Bounds, rng: np.random.Generator) -> None:
        import cma

        super().__init__(bounds, rng)
        x0 = np.asarray(params.x0, dtype=float) if params.x0 is not None else (bounds.lower + bounds.upper) / 2
        bounds.check(x0, "x0")
        opts = {
            "bounds": [bounds.lower.tolist(), bounds.upper.tolist()],
            "seed": int(rng.integers(1, 2**31 - 1)),
            "verbose": -9,
            "verb_disp": 0,
            "verb_log": 0,
        }
        if params.popsize:
            opts["popsize"] = params.popsize
        self.es = cma.CMAEvolutionStrategy(x0.tolist(), params.sigma0 * float(bounds.span.mean()), opts)

    def ask(self) -> np.ndarray:
        return np.array(self.es.ask())

    def tell(self, xs: np.ndarray, costs: np.ndarray) -> None:
        self._record(xs, costs)
        if len(xs) < self.es.popsize:
            # the budget ended inside a generation (the loop asks for fewer): pycma updates its
            # distribution from whole generations only, so the last partial one is recorded, not told
            return
        self.es.tell(list(xs), list(map(float, costs)))

    @property
    def done(self) -> bool:
        return bool(self.es.stop())


_STOP = object()


class _Stopped(Exception):
    pass


class NelderMeadParams(Params):
    x0: list[float] | None = Field(None, description="start; default the centre of the bounds")
    initial_step: float = Field(0.1, gt=0, description="initial simplex edge, fraction of each gene's range")
    initial_simplex: list[list[float]] | None = Field(None, description="explicit (d+1, d) initial simplex")
    reevaluate_every: int = Field(0, ge=0, description="re-evaluate the best point every k evaluations (0: never)")
    xatol: float = Field(1e-4, gt=0, description="scipy xatol")
    fatol: float = Field(1e-6, gt=0, description="scipy fatol")


class NelderMead(_Base):
    def __init__(self, params: NelderMeadParams, bounds: Bounds, rng: np.random.Generator) -> None:
        super().__init__(bounds, rng)
        self.p = params
        x0 = np.asarray(params.x0, dtype=float) if params.x0 is not None else (bounds.lower + bounds.upper) / 2
        bounds.check(x0, "x0")
        if params.initial_simplex is not None:
            simplex = np.asarray(params.initial_simplex, dtype=float)
            if simplex.shape != (bounds.dim + 1, bounds.dim):
                from gaitstack import GaitstackError

                raise GaitstackError(
                    f"initial_simplex has shape {simplex.shape}, expected {(bounds.dim + 1, bounds.dim)}",
                    where="initial_simplex",
                )
        else:
            simplex = np.vstack([x0, x0 + np.diag(params.initial_step * bounds.span)])
        self.simplex0 = bounds.clip(simplex)
        self._asks: queue.Queue = queue.Queue(maxsize=1)
        self._tells: queue.Queue = queue.Queue(maxsize=1)
        self._finished = False
        self._repeat: dict[bytes, list[float]] = {}
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _objective(self, x: np.ndarray) -> float:
        self._asks.put(np.array(x, dtype=float))
        value = self._tells.get()
        if value is _STOP:
            raise _Stopped
        return value

    def close(self) -> None:
        """Stop scipy's worker thread (the budget ran out before it converged)."""
        if not self._finished and self._thread.is_alive():
            try:
                self._tells.put_nowait(_STOP)
            except queue.Full:
                pass
            self._thread.join(timeout=1.0)

    def _run(self) -> None:
        try:
            self._minimize()
        except _Stopped:
            pass
        self._finished = True
        try:
            self._asks.put_nowait(None)
        except queue.Full:
            pass

    def _minimize(self) -> None:
        from scipy.optimize import minimize  # here: scipy.optimize costs 0.3 s at import

        minimize(
            self._objective,
            self.simplex0[0],
            method="Nelder-Mead",
            bounds=list(zip(self.bounds.lower, self.bounds.upper)),
            options={"initial_simplex": self.simplex0, "xatol": self.p.xatol, "fatol": self.p.fatol, "maxfev": 10**9},
        )

    def ask(self) -> np.ndarray:
        x = self._asks.get()
        if x is None:
            self._finished = True
            return np.zeros((0, self.bounds.dim))
        self._pending = x
        return x[None, :]

    def tell(self, xs: np.ndarray, costs: np.ndarray) -> None:
        if len(costs) == 0:
            return
        cost = float(costs[0])
        k = self.p.reevaluate_every
        key = xs[0].tobytes()
        if k and key in self._repeat:  # averaging repeated evaluations of the same point (noisy trials)
            self._repeat[key].append(cost)
            cost = float(np.mean(self._repeat[key]))
        elif k:
            self._repeat[key] = [cost]
        self._record(xs, [cost])
        self._tells.put(cost)

    @property
    def done(self) -> bool:
        return self._finished


OPTIMIZERS = {
    "random-search": (RandomSearch, RandomSearchParams),
    "ga": (GeneticAlgorithm, GAParams),
    "cma-es": (CMAES, CMAESParams),
    "nelder-mead": (NelderMead, NelderMeadParams),
}
