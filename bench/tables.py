"""The measured tables of docs/ and the README, written from the benches' result files in
bench/data/.

    python bench/tables.py                 # rewrite every table in docs/*.md from bench/data
    python bench/tables.py --check         # exit 1 naming each table that disagrees with its data
    python bench/tables.py --make fast     # re-make the fast benches' data, then the tables
    python bench/tables.py --make all      # ... every bench's (hours: see --list)
    python bench/tables.py --make experiment --make stop_latency     # some of them
    python bench/tables.py --list          # the data files, their commands and run times

A table sits in a docs page between ``<!-- table:NAME -->`` and ``<!-- /table -->``; everything
between the markers is generated: the table, then the data file, the command that made it,
the date and the machine. A table whose data file does not exist yet says so and gives the
command. Each result file (contact_path_teach/bench_data.py) holds the per-run records the
table is computed from, so editing one number of a table by hand makes ``--check`` fail.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import importlib.util
import os
from pathlib import Path
import re
import statistics
import subprocess
import sys
import time
from typing import Any, Callable

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from contact_path_teach.bench_data import load_bench_data  # noqa: E402

DOCS = REPO / 'docs'
DATA = REPO / 'bench' / 'data'
END = '<!-- /table -->'


@dataclass(frozen=True)
class Source:
    """One result file: how it is made (shell commands run from the repository, in order; one
    of them writes bench/data/<name>.json) and about how long that takes on this machine."""

    name: str
    steps: tuple[str, ...]
    minutes: float
    fast: bool = False


@dataclass(frozen=True)
class Table:
    """A docs table: the result files it reads and the function that writes it from them."""

    name: str
    sources: tuple[str, ...]
    render: Callable[..., str]


# --- result files --------------------------------------------------------------------------
# --resume: the files a previous run wrote are kept (each depends only on the seed and index)
GEN = 'contact-path-teach generate --seed {s} --count 60 --out out/generated{suffix} --resume'
SOURCES = {s.name: s for s in (
    Source('experiment', (
        'contact-path-teach experiment --out out/experiment --optimizer batch-search '
        '--optimizer nelder-mead-paper --workers 1 --data bench/data/experiment.json',
        'cp out/experiment/success_table.png out/experiment/corrections_boxplot.png docs/'),
        1.5, fast=True),
    Source('stop_latency', (
        'python bench/stop_latency.py --out out/stop_latency '
        '--data bench/data/stop_latency.json',),
        6, fast=True),
    Source('optimizers', (
        'contact-path-teach experiment --out out/experiment --optimizer batch-search '
        '--optimizer nelder-mead-paper --workers 1 --data bench/data/experiment.json',
        'python bench/optimizers.py out/experiment --optimizer batch-search '
        '--optimizer nelder-mead-rotated --optimizer nelder-mead-paper '
        '--data bench/data/optimizers.json'), 4, fast=True),
    Source('contact_calibration', (
        'python bench/contact_calibration.py --scenarios config/scenarios '
        '--data bench/data/contact_calibration.json',), 0.5, fast=True),
    Source('compliant_obstacles', (
        'python bench/compliant_obstacles.py --data bench/data/compliant_obstacles.json',),
        0.3, fast=True),
    Source('experiment_generated_s1', (
        GEN.format(s=1, suffix=''),
        'contact-path-teach experiment --scenarios out/generated --out out/experiment_generated '
        '--method joint --optimizer batch-search --optimizer nelder-mead-paper --workers 1 '
        '--no-plots --data bench/data/experiment_generated_s1.json'), 8),
    Source('experiment_generated_s2', (
        GEN.format(s=2, suffix='_s2'),
        'contact-path-teach experiment --scenarios out/generated_s2 '
        '--out out/experiment_generated_s2 --method joint --optimizer batch-search '
        '--optimizer nelder-mead-paper --workers 1 --no-plots '
        '--data bench/data/experiment_generated_s2.json'), 8),
    Source('optimizers_generated', (
        GEN.format(s=1, suffix=''),
        'contact-path-teach experiment --scenarios out/generated --out out/experiment_generated '
        '--method joint --optimizer batch-search --optimizer nelder-mead-paper --workers 1 '
        '--no-plots --data bench/data/experiment_generated_s1.json',
        'python bench/optimizers.py out/experiment_generated --optimizer batch-search '
        '--optimizer nelder-mead-paper --data bench/data/optimizers_generated.json'), 12),
    Source('sensitivity', (
        GEN.format(s=1, suffix=''),
        'python bench/sensitivity.py --plot-dir docs --data bench/data/sensitivity.json',), 8),
    Source('noise_and_force', (
        'python bench/noise_and_force.py --data bench/data/noise_and_force.json',), 16),
    Source('paper_comparison', (
        GEN.format(s=1, suffix=''), GEN.format(s=2, suffix='_s2'),
        'contact-path-teach experiment --profile paper --method joint --method hand '
        '--out out/paper_patterns --workers 1 --no-plots',
        'contact-path-teach experiment --profile paper --method joint --method hand '
        '--scenarios out/generated --out out/paper_s1 --workers 1 --no-plots',
        'contact-path-teach experiment --profile paper --method joint --method hand '
        '--scenarios out/generated_s2 --out out/paper_s2 --workers 1 --no-plots',
        'python bench/paper_comparison.py out/paper_patterns out/paper_s1 out/paper_s2 '
        '--data bench/data/paper_comparison.json'), 20),
    Source('ablation', (
        'python bench/ablation.py --out out/ablation --set patterns --set gen:1:60 '
        '--data bench/data/ablation.json',), 65),
    Source('touch_safety', (
        'for s in 1 2 3 4 5 6 7; do n=$([ $s -le 2 ] && echo 60 || echo 30); '
        'contact-path-teach generate --seed $s --count $n --out out/gen/s$s --resume; done',
        'python bench/touch_safety.py --scenarios config/scenarios out/gen/s1 out/gen/s2 '
        'out/gen/s3 out/gen/s4 out/gen/s5 out/gen/s6 out/gen/s7 --limit 65 --limit 30 '
        '--config safe --config default --json out/touch_safety.json '
        '--plot docs/touch_safety.png --data bench/data/touch_safety.json'), 40),
    Source('sessions', (
        'python bench/sessions.py --out out/sessions --set patterns --set gen:1:60 '
        '--set gen:2:60 --set gen:3:30 --set gen:4:30 --set gen:5:30 --set gen:6:30 '
        '--set gen:7:30 --set gen:8:30 --set gen:9:30 --set gen:10:30 --set gen:11:30 '
        '--set gen:12:30 --set gen:13:30 --set gen:14:30 --set gen:15:30 --set gen:16:30 '
        '--set gen:17:30 --data bench/data/sessions.json',), 90),
    Source('touch_safety_low', (
        'for s in 1 2 3 4 5 6 7; do n=$([ $s -le 2 ] && echo 60 || echo 30); '
        'contact-path-teach generate --seed $s --count $n --out out/gen/s$s --resume; done',
        'python bench/touch_safety.py --scenarios config/scenarios out/gen/s1 out/gen/s2 '
        'out/gen/s3 out/gen/s4 out/gen/s5 out/gen/s6 out/gen/s7 --limit 25 --limit 20 '
        '--config safe --config default --json out/touch_safety_low.json '
        '--data bench/data/touch_safety_low.json'), 75),
    Source('touch_safety_cone', (
        'python bench/touch_safety.py --scenarios config/scenarios --limit 65 --config safe '
        '--set contact_normal_cone_deg=45 --json out/touch_safety_cone.json '
        '--data bench/data/touch_safety_cone.json',), 15),
    *(Source(f'touch_safety_{arm}', (
        f'contact-path-teach generate --arm {arm} --seed 1 --count 60 '
        f'--out out/generated_{arm} --resume',
        f'python bench/touch_safety.py --scenarios config/scenarios/{arm} out/generated_{arm} '
        f'--limit 65 --config safe --config default --json out/touch_safety_{arm}.json '
        f'--data bench/data/touch_safety_{arm}.json'), 60) for arm in ('ur5', 'panda')),
    *(Source(f'experiment_{arm}', (
        f'contact-path-teach experiment --arm {arm} --method joint --optimizer batch-search '
        f'--optimizer nelder-mead-paper --workers 1 --no-plots --out out/experiment_{arm} '
        f'--data bench/data/experiment_{arm}.json',), 5) for arm in ('ur5', 'panda')),
    *(Source(f'experiment_generated_{arm}', (
        f'contact-path-teach generate --arm {arm} --seed 1 --count 60 '
        f'--out out/generated_{arm} --resume',
        f'contact-path-teach experiment --arm {arm} --scenarios out/generated_{arm} '
        f'--method joint --optimizer batch-search --optimizer nelder-mead-paper --workers 1 '
        f'--no-plots --out out/experiment_generated_{arm} '
        f'--data bench/data/experiment_generated_{arm}.json'), 25) for arm in ('ur5', 'panda')),
)}


# --- formatting helpers --------------------------------------------------------------------
def _median(values: list[float]) -> float | None:
    return statistics.median(values) if values else None


def _f(value: float | None, fmt: str = '.1f') -> str:
    return '-' if value is None else format(value, fmt)


def _bench(name: str) -> Any:
    """bench/<name>.py as a module (its table functions)."""
    spec = importlib.util.spec_from_file_location(f'bench_{name}', REPO / 'bench' / f'{name}.py')
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # dataclasses look their module up
    sys.path.insert(0, str(REPO / 'bench'))
    spec.loader.exec_module(module)
    return module


# --- the tables ----------------------------------------------------------------------------
def _groups(records: list[dict[str, Any]]) -> dict[str, Any]:
    """cli.experiment_groups, methods in the paper's order (joint space first)."""
    from contact_path_teach.cli import experiment_groups
    from contact_path_teach.core.costs import METHODS
    present = {r['method'] for r in records}
    return experiment_groups(records, [m for m in METHODS if m in present])


def experiment_success(data: dict[str, Any]) -> str:
    """Paper Table 2 beside ours: per method and optimiser."""
    paper = data.get('paper', {}).get('success', {'joint': 0.8, 'hand': 0.5})
    lines = ['| method | optimizer | paper | ours | median corrections (successes) | '
             'median ms/correction | contact parts right |',
             '|---|---|---|---|---|---|---|']
    for g in _groups(data['records']).values():
        med = g['median_corrections_successful']
        lines.append(f'| {g["method"]} | {g["optimizer"]} | {paper[g["method"]]:.0%} | '
                     f'{g["successes"]}/{g["runs"]} ({g["success_rate"]:.0%}) | '
                     f'{_f(med)} | {_f(g["median_ms_per_correction"], ".0f")} | '
                     f'{g["part_agree"]}/{g["contacts"]} |')
    return '\n'.join(lines)


def experiment_runs(data: dict[str, Any]) -> str:
    """Per scenario (paper Table 3): corrections, ms per correction, sim and wall time."""
    lines = ['| scenario | method | optimizer | success | corrections | ms/correction (median) '
             '| sim s | wall s |', '|---|---|---|---|---|---|---|---|']
    for r in data['records']:
        lines.append(f'| {r["scenario"]} | {r["method"]} | {r["optimizer"]} | '
                     f'{"yes" if r["success"] else "no"} | {r["corrections"]} | '
                     f'{r["ms_per_correction_median"]:.0f} | {r["total_sim_time_s"]:.1f} | '
                     f'{r["wall_time_s"]:.1f} |')
    return '\n'.join(lines)


def experiment_touches(data: dict[str, Any]) -> str:
    """Per optimiser, over both methods: corrections, detection delay, peak force, tracking."""
    lines = ['| optimizer | sessions | corrections in all / max | detection after the first '
             'touch, median / max [ms] | peak contact force, median / max [N] | hand tracking '
             'error, max [mm] | sim time per session, min - max [s] | wall time per session, '
             'min - max [s] |', '|---|---|---|---|---|---|---|---|']
    for opt in dict.fromkeys(r['optimizer'] for r in data['records']):
        sel = [r for r in data['records'] if r['optimizer'] == opt]
        delays = [d for r in sel for d in r.get('detection_delay_ms', [])]
        peaks = [r['peak_contact_force_n'] for r in sel if r['contacts']]
        track = [r['max_tracking_error_m'] for r in sel if r.get('max_tracking_error_m')]
        sim = [r['total_sim_time_s'] for r in sel]
        wall = [r['wall_time_s'] for r in sel]
        lines.append(f'| {opt} | {len(sel)} | {sum(r["corrections"] for r in sel)} / '
                     f'{max(r["corrections"] for r in sel)} | {_f(_median(delays), ".0f")} / '
                     f'{_f(max(delays, default=None), ".0f")} | {_f(_median(peaks), ".0f")} / '
                     f'{_f(max(peaks, default=None), ".0f")} | '
                     f'{_f(max(track) * 1e3 if track else None, ".2f")} | '
                     f'{min(sim):.1f} - {max(sim):.1f} | {min(wall):.1f} - {max(wall):.1f} |')
    return '\n'.join(lines)


def headline(data: dict[str, Any]) -> str:
    """The paper's Table 2 and Table 3 example beside the default on the ten patterns."""
    paper = data.get('paper') or {'success': {'joint': 0.8, 'hand': 0.5},
                                  'example': {'joint': {'corrections': 2, 'ms': 1448},
                                              'hand': {'corrections': 23, 'ms': 185}}}
    groups = {g['method']: g for g in _groups(data['records']).values()
              if g['optimizer'] == 'batch-search'}
    runs = {m: [r for r in data['records'] if r['method'] == m and
                r['optimizer'] == 'batch-search'] for m in groups}
    lines = ['| | paper, with g1^theta | paper, without | here, with g1^theta | here, without |',
             '|---|---|---|---|---|']
    ex = paper['example']
    lines.append(f'| solved (Table 2) | {paper["success"]["joint"]:.0%} | '
                 f'{paper["success"]["hand"]:.0%} | ' + ' | '.join(
                     f'{groups[m]["successes"]}/{groups[m]["runs"]}' for m in ('joint', 'hand'))
                 + ' |')
    lines.append(f'| corrections (Table 3: one example; here median / max) | '
                 f'{ex["joint"]["corrections"]} | {ex["hand"]["corrections"]} | ' + ' | '.join(
                     f'{statistics.median(r["corrections"] for r in runs[m]):g} / '
                     f'{max(r["corrections"] for r in runs[m])}' for m in ('joint', 'hand'))
                 + ' |')
    lines.append(f'| time per correction [ms] (here: median) | {ex["joint"]["ms"]:,} | '
                 f'{ex["hand"]["ms"]} | ' + ' | '.join(
                     f'{groups[m]["median_ms_per_correction"]:.0f}' for m in ('joint', 'hand'))
                 + ' |')
    return '\n'.join(lines)


def generated_success(*datas: dict[str, Any]) -> str:
    """The generated sets: one row per set and optimiser."""
    lines = ['| scenarios | method | optimizer | solved | median corrections (successes) | '
             'corrections in all | median ms/correction | contact parts right |',
             '|---|---|---|---|---|---|---|---|']
    for data in datas:
        label = data['name'].replace('experiment_generated_', 'generated ')
        for g in _groups(data['records']).values():
            sel = [r for r in data['records'] if r['method'] == g['method']
                   and r['optimizer'] == g['optimizer']]
            lines.append(f'| {label} ({g["runs"]}) | {g["method"]} | {g["optimizer"]} | '
                         f'{g["successes"]}/{g["runs"]} | '
                         f'{_f(g["median_corrections_successful"])} | '
                         f'{sum(r["corrections"] for r in sel)} | '
                         f'{_f(g["median_ms_per_correction"], ".0f")} | '
                         f'{g["part_agree"]}/{g["contacts"]} |')
    return '\n'.join(lines)


def other_arms(*datas: dict[str, Any]) -> str:
    """The UR5's and the Panda's patterns and generated sets."""
    lines = ['| arm | scenarios | optimizer | solved | corrections (median / max / in all) | '
             'median ms/correction | contact parts right | peak force median / max [N] |',
             '|---|---|---|---|---|---|---|---|']
    for data in datas:
        arm = data['records'][0].get('arm') or data['name'].rsplit('_', 1)[-1]
        kind = 'generated' if '_generated_' in data['name'] else 'patterns'
        for g in _groups(data['records']).values():
            sel = [r for r in data['records'] if r['method'] == g['method']
                   and r['optimizer'] == g['optimizer']]
            corr = [r['corrections'] for r in sel]
            peaks = [r['peak_contact_force_n'] for r in sel if r['contacts']]
            lines.append(f'| {arm} | {len(sel)} {kind} | {g["optimizer"]} | '
                         f'{g["successes"]}/{g["runs"]} | {statistics.median(corr):g} / '
                         f'{max(corr)} / {sum(corr)} | '
                         f'{_f(g["median_ms_per_correction"], ".0f")} | '
                         f'{g["part_agree"]}/{g["contacts"]} | {_f(_median(peaks), ".0f")} / '
                         f'{_f(max(peaks, default=None), ".0f")} |')
    return '\n'.join(lines)


def _records_table(bench: str, function: str = 'tables') -> Callable[..., str]:
    """A table the bench script itself writes from its records (``bench.<function>``)."""
    def render(data: dict[str, Any]) -> str:
        return getattr(_bench(bench), function)(data['records']).strip()
    render.__doc__ = f'bench/{bench}.py {function}(records)'
    return render


def _part(bench: str, index: int, function: str = 'tables') -> Callable[..., str]:
    """One of the tables (blocks separated by a blank line) a bench writes."""
    def render(data: dict[str, Any]) -> str:
        text = getattr(_bench(bench), function)(data['records']).strip()
        return text.split('\n\n')[index].strip()
    return render


TABLES = {t.name: t for t in (
    Table('headline', ('experiment',), headline),
    Table('experiment', ('experiment',), experiment_success),
    Table('experiment_runs', ('experiment',), experiment_runs),
    Table('experiment_touches', ('experiment',), experiment_touches),
    Table('generated', ('experiment_generated_s1', 'experiment_generated_s2'),
          generated_success),
    Table('other_arms', ('experiment_ur5', 'experiment_generated_ur5', 'experiment_panda',
                         'experiment_generated_panda'), other_arms),
    Table('stop_latency', ('stop_latency',), _records_table('stop_latency')),
    Table('optimizers', ('optimizers',), _records_table('optimizers')),
    Table('optimizers_generated', ('optimizers_generated',), _records_table('optimizers')),
    Table('contact_calibration', ('contact_calibration',),
          _records_table('contact_calibration')),
    Table('compliant_obstacles', ('compliant_obstacles',),
          _records_table('compliant_obstacles')),
    Table('sensitivity', ('sensitivity',), _records_table('sensitivity')),
    Table('noise', ('noise_and_force',), _part('noise_and_force', 0)),
    Table('force_limit', ('noise_and_force',), _part('noise_and_force', 1)),
    Table('paper_comparison', ('paper_comparison',), _part('paper_comparison', 0)),
    Table('paper_lever', ('paper_comparison',), _part('paper_comparison', 1)),
    Table('ablation', ('ablation',), _records_table('ablation')),
    Table('sessions', ('sessions',), _records_table('sessions')),
    Table('touch_safety', ('touch_safety',), _records_table('touch_safety', 'tables_of')),
    Table('touch_safety_low', ('touch_safety_low',),
          _records_table('touch_safety', 'tables_of')),
    Table('touch_safety_cone', ('touch_safety_cone',),
          _records_table('touch_safety', 'tables_of')),
    Table('touch_safety_ur5', ('touch_safety_ur5',), _records_table('touch_safety', 'tables_of')),
    Table('touch_safety_panda', ('touch_safety_panda',),
          _records_table('touch_safety', 'tables_of')),
)}


# --- docs blocks ---------------------------------------------------------------------------
def _machine(data: dict[str, Any]) -> str:
    m = data['machine']
    load = f', load {m["load_5min"]:g}' if m.get('load_5min') is not None else ''
    return f'{m.get("cpu", "?")}, {m.get("cores", "?")} cores{load}'


def _link(path: Path, page: Path) -> str:
    """A page's link to a result file: from a page of docs/ up one, from the README at the
    top of the repository."""
    up = '' if page.name == 'README.md' else '../'
    return f'[`bench/data/{path.name}`]({up}bench/data/{path.name})'


def block(name: str, page: Path, data_dir: Path = DATA) -> str:
    """The generated text of table ``name`` (without its markers) as it belongs in ``page``."""
    if name not in TABLES:
        raise KeyError(f'{page}: unknown table {name!r} (bench/tables.py TABLES: '
                       f'{", ".join(sorted(TABLES))})')
    table = TABLES[name]
    files = [data_dir / f'{s}.json' for s in table.sources]
    missing = [f for f in files if not f.exists()]
    if missing:
        lines = ['*Not yet generated.* Its data, made by:', '']
        for s in table.sources:
            if (data_dir / f'{s}.json').exists():
                continue
            src = SOURCES[s]
            lines += [f'    {step}' for step in src.steps]
            lines.append(f'    # about {src.minutes:g} min on the 2-core machine; '
                         f'or: python bench/tables.py --make {s}')
        return '\n'.join(lines)
    datas = [load_bench_data(f) for f in files]
    text = table.render(*datas).rstrip()
    notes = [f'Data: {_link(f, page)}, made by `{d["command"]}` on {d["date"]} '
             f'({_machine(d)}{", commit " + d["commit"] if d.get("commit") else ""}).'
             for f, d in zip(files, datas)]
    return text + '\n\n' + '\n'.join(notes)


MARKER = re.compile(r'^<!-- table:(\w+) -->$', re.M)


def _spans(text: str, page: Path) -> list[tuple[str, int, int]]:
    """(name, end of the opening marker, start of the closing one) of every table block; a
    marker counts only on a line of its own (a page may quote the syntax)."""
    spans = []
    for m in MARKER.finditer(text):
        end = text.find('\n' + END, m.end())
        if end < 0:
            raise ValueError(f'{page}: table {m.group(1)!r} has no {END}')
        spans.append((m.group(1), m.end(), end + 1))
    return spans


def render_page(text: str, page: Path, data_dir: Path = DATA) -> str:
    """``text`` with every table block written anew."""
    out, pos = [], 0
    for name, head_end, end in _spans(text, page):
        out += [text[pos:head_end], '\n', block(name, page, data_dir), '\n']
        pos = end
    out.append(text[pos:])
    return ''.join(out)


def pages(docs: Path) -> list[Path]:
    """The pages with tables: docs/*.md and, beside the docs folder, README.md."""
    readme = docs.parent / 'README.md'
    return sorted(docs.glob('*.md')) + ([readme] if readme.exists() else [])


def check(docs: Path = DOCS, data_dir: Path = DATA) -> list[str]:
    """The tables of ``docs`` that disagree with their data, as ``page: table`` lines."""
    problems = []
    for page in pages(docs):
        text = page.read_text()
        fresh = render_page(text, page, data_dir)
        if fresh == text:
            continue
        old_blocks = _blocks(text, page)
        new_blocks = _blocks(fresh, page)
        for name, body in new_blocks.items():
            if old_blocks.get(name) != body:
                problems.append(f'{page.relative_to(REPO) if page.is_relative_to(REPO) else page}'
                                f': table {name} differs from its data')
    return problems


def _blocks(text: str, page: Path) -> dict[str, str]:
    return {name: text[head_end:end] for name, head_end, end in _spans(text, page)}


def write(docs: Path = DOCS, data_dir: Path = DATA) -> list[Path]:
    changed = []
    for page in pages(docs):
        text = page.read_text()
        fresh = render_page(text, page, data_dir)
        if fresh != text:
            page.write_text(fresh)
            changed.append(page)
    return changed


def make(names: list[str]) -> int:
    """Runs the steps of these result files in turn (each step once), with progress."""
    chosen: list[Source] = []
    for n in names:
        if n == 'fast':
            chosen += [s for s in SOURCES.values() if s.fast]
        elif n == 'all':
            chosen += list(SOURCES.values())
        elif n in SOURCES:
            chosen.append(SOURCES[n])
        else:
            raise SystemExit(f'--make {n}: not a result file (one of fast, all, '
                             f'{", ".join(SOURCES)})')
    steps = list(dict.fromkeys(step for s in chosen for step in s.steps))
    env_bin = str(Path(sys.executable).parent)
    total = sum(s.minutes for s in dict.fromkeys(chosen))
    print(f'{len(steps)} steps for {len(chosen)} result files, about {total:g} min on the '
          '2-core machine', flush=True)
    t0 = time.perf_counter()
    for i, step in enumerate(steps, 1):
        print(f'[{i}/{len(steps)} {time.perf_counter() - t0:6.0f} s] {step}', flush=True)
        env = {**os.environ, 'PATH': env_bin + os.pathsep + os.environ.get('PATH', '')}
        done = subprocess.run(['bash', '-c', step], cwd=REPO, env=env)
        if done.returncode not in (0, 1):       # 1: a bench that reports a failed session
            print(f'step failed (exit {done.returncode}): {step}', file=sys.stderr)
            return done.returncode
    for page in write():
        print(f'tables written: {page.relative_to(REPO)}')
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--check', action='store_true',
                    help='write nothing; exit 1 if a table disagrees with its data')
    ap.add_argument('--make', action='append', metavar='NAME',
                    help='re-make these result files first (fast, all, or a name of --list)')
    ap.add_argument('--list', action='store_true', help='the result files and their commands')
    ap.add_argument('--docs', default=str(DOCS))
    ap.add_argument('--data-dir', default=str(DATA))
    args = ap.parse_args(argv)
    if args.list:
        for s in SOURCES.values():
            there = 'written' if (DATA / f'{s.name}.json').exists() else 'not yet generated'
            print(f'{s.name} ({"fast, " if s.fast else ""}about {s.minutes:g} min; {there}):')
            for step in s.steps:
                print(f'    {step}')
        return 0
    if args.make:
        return make(args.make)
    docs, data_dir = Path(args.docs), Path(args.data_dir)
    if args.check:
        problems = check(docs, data_dir)
        for p in problems:
            print(p)
        if problems:
            print('re-write them with: python bench/tables.py', file=sys.stderr)
        return 1 if problems else 0
    for page in write(docs, data_dir):
        print(f'tables written: {page}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
