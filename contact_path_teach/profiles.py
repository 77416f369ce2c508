"""Our extensions of the paper's method, in one place, and the profiles built from them.

Every extension is a named set of settings that switches it off, which is what the paper
does (``Extension.off``): a cost or simulator parameter (``costs.NAME`` / ``sim.NAME``) or
the optimiser (``optimizer``). The ``paper`` profile is the default with every extension
off: the paper's method exactly (G1..G5 from the contacts alone, Eq. 1 contact torques,
Nelder-Mead with the paper's simplex); ``default`` is ``config/teaching.yaml`` with the
default optimiser. ``bench/ablation.py`` removes each extension from the default one at a
time and adds each to the paper's.

An extension added elsewhere joins the profile and the ablation by being listed here (or
given to ``register``). An opt-in extension (``on`` given: the settings that switch it on) is
off in config/teaching.yaml and on in the ``safe`` profile (config/safe.yaml):
``point_speed_limit``, ``windowed_debounce`` and ``low_pass``; the ablation adds it to the
default instead of taking it away.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
import math
from pathlib import Path
from typing import Any, Iterable

import yaml

from contact_path_teach import share_path
from contact_path_teach.core.costs import CostParams
from contact_path_teach.core.errors import ScenarioError
from contact_path_teach.core.optimizers import DEFAULT_OPTIMIZER
from contact_path_teach.sim.arm_sim import SimParams

__all__ = ['EXTENSIONS', 'Extension', 'PAPER_OPTIMIZER', 'PROFILES', 'Settings', 'extension',
           'profile_file', 'register', 'settings', 'write_params']

PAPER_OPTIMIZER = 'nelder-mead-paper'


@dataclass(frozen=True)
class Extension:
    """One of our additions to the paper's method and the settings that take it away."""

    name: str
    what: str
    off: dict[str, Any]                         # 'costs.x' | 'sim.x' | 'optimizer' -> value
    needs: tuple[str, ...] = ()                 # extensions it works through
    # opt-in (not in config/teaching.yaml): the settings that switch it on; the ``safe``
    # profile is the default with every opt-in extension on
    on: dict[str, Any] | None = None

    @property
    def opt_in(self) -> bool:
        return self.on is not None


EXTENSIONS: list[Extension] = [
    Extension('inverse_dynamics', 'contact torque tau_s - RNEA(q, dq, ddq) (paper: Eq. 1, '
              'tau_s - tau_g)', {'sim.estimator': 'gravity'}),
    Extension('backoff', 'back off 5 mm along the path after a stop', {'sim.backoff_m': 0.0}),
    Extension('speed_cap', 'hand speed capped by the contact force limit',
              {'sim.force_limit_n': 1e9}),
    Extension('point_speed_limit', 'every point of the arm that can touch under its own '
              'permissible speed (off: the hand speed cap)',
              {'sim.speed_limit': 'hand'}, ('speed_cap',), {'sim.speed_limit': 'points'}),
    Extension('windowed_debounce', '5 samples over a threshold within 100 confirm a contact '
              '(paper: 5 in a row)', {'sim.debounce_window': 5},
              on={'sim.debounce_window': 100}),
    Extension('low_pass', 'or the low-passed contact torque over 0.7 of a threshold for 5 '
              'samples', {'sim.filter_factor': 0.0}, on={'sim.filter_factor': 0.7}),
    Extension('batch_search', 'batched global-then-local search (paper: Nelder-Mead, its '
              'simplex)', {'optimizer': PAPER_OPTIMIZER}),
    Extension('g6_limits', 'G6: joint limits, base axis, tool-down workspace',
              {'costs.alpha_limits': 0.0}),
    Extension('feasibility_retries', 'solve again with G5, G6 x10, x100 if out of reach',
              {'costs.feasibility_retries': 0}),
    Extension('repeats', 'repeated contacts count more (G1 weights, G7 scale)',
              {'costs.repeat_gain': 0.0}),
    Extension('body_cost', 'G7: every part of the arm keeps off where contacts put obstacles',
              {'costs.alpha_body': 0.0}),
    Extension('free_space', 'the executed passes, start and goal are known free: G7 '
              'obstacles there go', {'costs.free_space': False}, ('body_cost',)),
    Extension('push_direction', "G7's obstacle on the side the torque-estimated force "
              'pushed (off: the way the part moved)', {'costs.push_direction': False},
              ('body_cost',)),
    Extension('neighbour_links', "a share of an arm contact's G7 obstacle on the next link "
              'class', {'costs.body_neighbour': 0.0}, ('body_cost',)),
    Extension('surfaces', 'a downward push puts a horizontal surface into G7',
              {'costs.plane_radius': 0.0}, ('body_cost',)),
    Extension('below_known', 'a soft surface under the lowest known free point in G7',
              {'costs.below_weight': 0.0}, ('body_cost',)),
    Extension('tabu', 'G8: a path that touched is not taken again', {'costs.alpha_tabu': 0.0}),
]

PROFILES = ('default', 'paper', 'safe')


def register(ext: Extension) -> None:
    """Adds an extension (another module's) to the profiles and the ablation."""
    if any(e.name == ext.name for e in EXTENSIONS):
        raise ValueError(f'extension {ext.name!r} is already registered')
    EXTENSIONS.append(ext)


def extension(name: str) -> Extension:
    for ext in EXTENSIONS:
        if ext.name == name:
            return ext
    raise ScenarioError(f'unknown extension {name!r}; known: {[e.name for e in EXTENSIONS]}')


@dataclass
class Settings:
    """What a session runs with: cost and simulator parameters and the optimiser."""

    cost: CostParams
    sim: SimParams
    optimizer: str
    extensions_on: tuple[str, ...] = field(default_factory=tuple)

    def label(self) -> str:
        on = set(self.extensions_on)
        if on == default_extensions():
            return 'default'
        if on == {e.name for e in EXTENSIONS}:
            return 'safe'
        if not on:
            return 'paper'
        return '+'.join(sorted(on))


def default_extensions() -> set[str]:
    """The extensions config/teaching.yaml has on (every one but the opt-in)."""
    return {e.name for e in EXTENSIONS if not e.opt_in}


def _apply(cost: CostParams, sim: SimParams, optimizer: str, values: dict[str, Any]
           ) -> tuple[CostParams, SimParams, str]:
    cost_kw, sim_kw = {}, {}
    for key, value in values.items():
        if key == 'optimizer':
            optimizer = value
            continue
        section, _, name = key.partition('.')
        target = {'costs': (cost, cost_kw), 'sim': (sim, sim_kw)}.get(section)
        if target is None or not hasattr(target[0], name):
            raise ScenarioError(f'extension setting {key!r} names no cost or sim parameter')
        target[1][name] = value
    return replace(cost, **cost_kw), replace(sim, **sim_kw), optimizer


def settings(on: Iterable[str] | None = None, params_file: str | Path | None = None
             ) -> Settings:
    """The default settings (``params_file``, default config/teaching.yaml, and the default
    optimiser) with only the extensions ``on`` on (None: the default's, every one but the
    opt-in), and those they need."""
    from contact_path_teach.runner import load_params
    cost, sim = load_params(params_file)
    names = [e.name for e in EXTENSIONS]
    wanted = default_extensions() if on is None else set(on)
    for name in list(wanted):
        wanted |= set(extension(name).needs)
    optimizer = DEFAULT_OPTIMIZER
    for ext in EXTENSIONS:
        if ext.name not in wanted:
            cost, sim, optimizer = _apply(cost, sim, optimizer, ext.off)
        elif ext.opt_in:
            cost, sim, optimizer = _apply(cost, sim, optimizer, ext.on)
    return Settings(cost, sim, optimizer, tuple(n for n in names if n in wanted))


def profile(name: str, params_file: str | Path | None = None) -> Settings:
    """``default``, ``paper`` (every extension off) or ``safe`` (the default and every
    opt-in extension: the speed limit for every touch point and gentle-touch
    detection)."""
    if name not in PROFILES:
        raise ScenarioError(f'unknown profile {name!r}; choose from {list(PROFILES)}')
    on = {'default': None, 'paper': (), 'safe': [e.name for e in EXTENSIONS]}[name]
    return settings(on, params_file)


def profile_file(name: str) -> Path:
    """The shipped parameter file of a profile: config/teaching.yaml, config/paper.yaml,
    config/safe.yaml."""
    if name not in PROFILES:
        raise ScenarioError(f'unknown profile {name!r}; choose from {list(PROFILES)}')
    return share_path('config', 'teaching.yaml' if name == 'default' else f'{name}.yaml')


def params_mapping(s: Settings) -> dict[str, Any]:
    """``costs:`` and ``sim:`` of a teaching.yaml holding these settings."""
    costs = {f.name: (list(v) if isinstance(v := getattr(s.cost, f.name), tuple) else v)
             for f in fields(CostParams) if f.name != 'extra'}
    # per-arm values left unset (None) come from the arm file (SimParams.for_arm)
    sim = {f.name: (list(v) if isinstance(v := getattr(s.sim, f.name), tuple) else v)
           for f in fields(SimParams) if getattr(s.sim, f.name) is not None}
    return {'costs': costs, 'sim': sim}


def write_params(s: Settings, path: str | Path, header: str = '') -> Path:
    """A teaching.yaml for these settings (the optimiser is not a parameter of the file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = yaml.safe_dump(params_mapping(s), sort_keys=False, default_flow_style=False)
    path.write_text(header + text)
    return path


def same_settings(a: Settings, b: Settings) -> bool:
    """Equal up to the rounding a YAML file holds (pi/6 to 10 digits)."""
    ma, mb = params_mapping(a), params_mapping(b)
    for section in ('costs', 'sim'):
        if set(ma[section]) != set(mb[section]):
            return False
        for key, x in ma[section].items():
            y = mb[section][key]
            xs, ys = (x, y) if isinstance(x, list) else ([x], [y])
            for u, v in zip(xs, ys):
                if isinstance(u, (int, float)) and not isinstance(u, bool):
                    if not math.isclose(u, v, rel_tol=1e-9, abs_tol=1e-12):
                        return False
                elif u != v:
                    return False
    return a.optimizer == b.optimizer
