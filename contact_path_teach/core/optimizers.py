"""Optimisers for X* = argmin L(X, C) (method.md section 5); each a replaceable part.

- ``batch-search`` (default): symmetry-breaking shifts of the whole path, then a batched
  compass search, every stage one numpy call on a coarse sampling of L (see its docstring).
- ``nelder-mead-paper``: the paper's baseline, scipy's Nelder-Mead with the paper's initial
  simplex (the current via points plus one copy per coordinate moved by the same distance).
  It keeps the paper's failure: on a path through the centre of a contact's cost it can
  return the path unchanged (test_optimizers.py).
- ``nelder-mead-rotated``: Nelder-Mead from a regular simplex sized in metres, centred on
  the current path and rotated off the axes, restarted once (see its docstring).
- ``multistart-lbfgs``: L-BFGS-B from the current path and from copies of it shifted
  sideways (normal to the path, both ways, two directions): the shifted starts break the
  symmetry that stalls a local search at the centre of the cost. Gradients are central
  differences computed as one batch of 2D+1 paths per step (no analytic gradient: the
  chord-length knots make one error-prone, and the batch costs about two single evaluations).
- ``cma``: CMA-ES (the ``cma`` package) with one batch per generation, for comparison.
"""

from __future__ import annotations

from dataclasses import dataclass
import time
from typing import Callable

import numpy as np
from scipy.optimize import minimize

from contact_path_teach.core.costs import PathObjective

__all__ = ['OPTIMIZERS', 'DEFAULT_OPTIMIZER', 'OptimizationResult', 'optimize',
           'nelder_mead_paper', 'nelder_mead_rotated', 'regular_simplex', 'batch_search',
           'multistart_lbfgs', 'cma_es', 'lateral_directions']


@dataclass
class OptimizationResult:
    v: np.ndarray                   # optimised via vector
    fun: float                      # L at v
    fun_init: float                 # L at the start
    evaluations: int                # paths scored (batch members count one each)
    wall_ms: float
    optimizer: str


def nelder_mead_paper(obj: PathObjective, v0: np.ndarray, step: float = 0.05,
                      maxiter: int | None = None) -> np.ndarray:
    """Paper: initial simplex = v0 and v0 + step * e_i for each coordinate i [step in m]."""
    simplex = np.vstack([v0, v0 + step * np.eye(v0.size)])
    res = minimize(obj, v0, method='Nelder-Mead',
                   options={'initial_simplex': simplex, 'xatol': 1e-4, 'fatol': 1e-4,
                            'maxiter': maxiter or 200 * v0.size})
    return res.x


def regular_simplex(dim: int, edge: float, seed: int = 7) -> np.ndarray:
    """(dim+1, dim) vertices of a regular simplex of edge ``edge``, centroid at 0, rotated by a
    fixed random orthogonal matrix so no edge lies along a coordinate axis."""
    eye = np.eye(dim + 1)
    centred = eye - eye.mean(axis=0)                  # regular simplex in R^(dim+1), edge sqrt 2
    basis = np.linalg.svd(centred)[2][:dim]           # orthonormal basis of its hyperplane
    verts = centred @ basis.T * (edge / np.sqrt(2.0))
    rot = np.linalg.qr(np.random.default_rng(seed).normal(size=(dim, dim)))[0]
    return verts @ rot.T


def nelder_mead_rotated(obj: PathObjective, v0: np.ndarray, edge: float = 0.06,
                        restarts: int = 1) -> np.ndarray:
    """Nelder-Mead from a regular simplex of edge ``edge`` [m] centred on v0 and rotated off the
    axes: v0 is not a vertex and no vertex pair is symmetric about it, so the centroid of the
    others never coincides with the worst point (the paper's stall). Restarted from the best
    point with a half-size simplex, which also recovers from early collapse."""
    best = v0
    for i in range(restarts + 1):
        simplex = best + regular_simplex(v0.size, edge / (2 ** i), seed=7 + i)
        res = minimize(obj, best, method='Nelder-Mead',
                       options={'initial_simplex': simplex, 'xatol': 1e-3, 'fatol': 1e-3,
                                'maxiter': 100 * v0.size})
        if res.fun < obj(best):
            best = res.x
    return best


def _value_and_grad(obj: PathObjective, h: float = 1e-6) -> Callable:
    def fg(v: np.ndarray) -> tuple[float, np.ndarray]:
        d = v.size
        pert = np.vstack([v, v + h * np.eye(d), v - h * np.eye(d)])
        f = obj.batch(pert)
        return float(f[0]), (f[1:d + 1] - f[d + 1:]) / (2 * h)
    return fg


def lateral_directions(obj: PathObjective, v: np.ndarray) -> list[np.ndarray]:
    """Unit shifts of all via points normal to the path: +-sideways (horizontal), +-up-ish."""
    pts = obj.points(v)
    tangent = pts[-1] - pts[0]
    tangent /= np.linalg.norm(tangent) + 1e-12
    side = np.cross(tangent, [0.0, 0.0, 1.0])
    if np.linalg.norm(side) < 1e-6:
        side = np.array([1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    up = np.cross(side, tangent)
    n_via = pts.shape[0] - 2
    out = []
    for direction in (side, -side, up, -up):
        out.append(np.tile(direction, n_via))
    return out


def multistart_lbfgs(obj: PathObjective, v0: np.ndarray, shift: float = 0.1,
                     maxiter: int = 40, clear_g1: float = 0.5) -> np.ndarray:
    """L-BFGS-B from v0, then from v0 shifted sideways by ``shift`` [m] (symmetry breaking).

    Stops at the first start whose result is clear of every contact's cost (G1 < clear_g1):
    most corrections need one local search; a path through the centre of the cost needs two.
    """
    fg = _value_and_grad(obj)
    best_v, best_f = v0, obj(v0)
    for start in [v0] + [v0 + shift * d for d in lateral_directions(obj, v0)]:
        res = minimize(fg, start, jac=True, method='L-BFGS-B',
                       options={'maxiter': maxiter, 'gtol': 1e-3, 'ftol': 1e-7})
        if res.fun < best_f:
            best_v, best_f = res.x, float(res.fun)
        if obj.term_batch(best_v)['G1'][0] < clear_g1:
            break
    return best_v


def batch_search(obj: PathObjective, v0: np.ndarray,
                 scales: tuple[float, ...] = (0.06, 0.12, 0.2, 0.3), step: float = 0.02,
                 min_step: float = 6e-3, max_iter: int = 60,
                 search_samples: int | None = 26,
                 pattern_lengths: tuple[float, ...] = (1.0, 2.0, 4.0),
                 merged_lengths: tuple[float, ...] = (1.0, 2.0)) -> np.ndarray:
    """Batched global-then-local search; every stage scores its candidates in one call.

    1. Symmetry breaking: the current path and copies of it shifted normal to the path (4 axes
       and 4 diagonals) by each of ``scales`` [m], one batch; the best is the start. A path
       through the centre of a cost is a stationary point or a local minimum of L at the
       scale of sigma_x = 0.05 m (test_optimizers.py has a recorded case); shifts of the
       cost's own size and beyond see past it. The 0.3 m shift came with G7, whose obstacles
       along a whole link are wider than one contact's g1: without it 146 instead of 140
       corrections on the patterns and generated seeds 1, 2.
    2. Compass (pattern) search from there, one batch per iteration: every +-step move of
       each coordinate; the Hooke-Jeeves pattern move x + k (x - x_prev) for each k in
       ``pattern_lengths``; the previous iteration's improving coordinate moves merged into
       one, also at each of ``merged_lengths`` (so several coordinates move in one call, and
       a long way when the way is clear). The best improving candidate is taken, else the step
       halves, down to ``min_step`` [m]: steps of 20 and 10 mm by default (a 5 mm stage
       cost a quarter more time and did not take fewer corrections).

    Both stages score candidates on ``search_samples`` evaluation points instead of N_q
    (PathObjective.coarse; None: all N_q): a batch then costs about its fixed overhead. The
    result is accepted only if the full objective is no worse than at v0.
    """
    f = obj.coarse(search_samples).batch if search_samples and \
        search_samples < obj.params.n_q else obj.batch
    side, _, up, _ = lateral_directions(obj, v0)
    axes = [side, -side, up, -up] + [(a + b) / np.sqrt(2.0) for a in (side, -side)
                                     for b in (up, -up)]
    cands = np.vstack([v0] + [v0 + s * d for s in scales for d in axes])
    fc = f(cands)
    i = int(np.argmin(fc))
    x, fx = cands[i], float(fc[i])
    prev, merged = x, None
    eye = np.eye(v0.size)
    n = v0.size
    for _ in range(max_iter):
        if step < min_step:
            break
        rows = [x + step * eye, x - step * eye]
        if (x != prev).any():                   # after a move: extend it
            rows += [(x + k * (x - prev))[None] for k in pattern_lengths]
        if merged is not None:
            rows += [(x + k * merged)[None] for k in merged_lengths]
        trial = np.vstack(rows)
        ft = f(trial)
        gain_plus, gain_minus = fx - ft[:n], fx - ft[n:2 * n]
        delta = np.where((gain_plus > gain_minus) & (gain_plus > 0), step,
                         np.where(gain_minus > 0, -step, 0.0))
        j = int(np.argmin(ft))
        if ft[j] < fx - 1e-9:
            prev, x, fx = x, trial[j], float(ft[j])
            merged = delta if np.count_nonzero(delta) > 1 else None
        else:
            prev, merged = x, None
            step *= 0.5
    f_full = obj.batch(np.vstack([x, v0]))              # one call for both
    return x if f_full[0] <= f_full[1] else v0


def cma_es(obj: PathObjective, v0: np.ndarray, sigma0: float = 0.05, seed: int = 1,
           maxfevals: int = 3000) -> np.ndarray:
    import cma
    es = cma.CMAEvolutionStrategy(v0, sigma0, {'seed': seed, 'verbose': -9,
                                               'maxfevals': maxfevals, 'tolfun': 1e-6})
    while not es.stop():
        cands = es.ask()
        es.tell(cands, obj.batch(np.array(cands)).tolist())
    best = es.result.xbest
    return best if obj(best) < obj(v0) else v0


OPTIMIZERS: dict[str, Callable[[PathObjective, np.ndarray], np.ndarray]] = {
    'nelder-mead-rotated': nelder_mead_rotated,
    'batch-search': batch_search,
    'multistart-lbfgs': multistart_lbfgs,
    'nelder-mead-paper': nelder_mead_paper,
    'cma': cma_es,
}
DEFAULT_OPTIMIZER = 'batch-search'


def optimize(obj: PathObjective, v0: np.ndarray | None = None,
             name: str = DEFAULT_OPTIMIZER) -> OptimizationResult:
    """Runs optimiser ``name`` from ``v0`` (default: the objective's initial path)."""
    if name not in OPTIMIZERS:
        raise ValueError(f'unknown optimizer {name!r}; choose from {sorted(OPTIMIZERS)}')
    v0 = obj.v_init if v0 is None else np.asarray(v0, float)
    obj.anchor(v0)
    fun_init = obj(v0)
    obj.evaluations = 0
    t0 = time.perf_counter()
    v = np.asarray(OPTIMIZERS[name](obj, v0), float)
    wall_ms = (time.perf_counter() - t0) * 1e3
    evaluations = obj.evaluations
    return OptimizationResult(v, obj(v), fun_init, evaluations, wall_ms, name)
