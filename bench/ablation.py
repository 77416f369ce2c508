"""What each extension buys: the default without it, and the paper's method with it.

    python bench/ablation.py [--out out/ablation] [--set patterns --set gen:1:60 ...]
                             [--method joint --method hand] [--config NAME ...] [--data FILE]
    python bench/ablation.py --table out/ablation     # the table again from the records

Configurations (contact_path_teach/profiles.py, one list of extensions): ``default`` (every
extension on but the opt-in ones), ``default - X`` for each of those X (X off, and so are
those that work through it), ``default + Y`` for each opt-in extension Y (the safe profile's),
``paper`` (every extension off: the paper's method and optimiser) and
``paper + X`` (X on, with the extensions it needs). Each runs every scenario of the sets
(default: the 10 patterns and the generated seeds 1 and 2, ``bench/sessions.py`` set syntax)
with each method, one session at a time, every session written to
``OUT/<config>/<method>/runs/<scenario>.json`` as it ends: an interrupted run continues.
Prints a markdown table: solved, corrections in all, corrections per distinct obstacle
touched (median / max, MuJoCo's ground truth), total sim time, median ms per correction;
writes ``OUT/ablation.json``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
import time
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sessions  # noqa: E402

from contact_path_teach.bench_data import bench_command, write_bench_data  # noqa: E402
from contact_path_teach.profiles import EXTENSIONS, default_extensions, settings, write_params  # noqa: E402

DEFAULT_SETS = ('patterns', 'gen:1:60', 'gen:2:60')


def _with_dependents(name: str) -> set[str]:
    """``name`` and every extension that works through it (taking it away takes them too:
    ``settings`` would switch it on again for them)."""
    out = {name}
    while True:
        more = {e.name for e in EXTENSIONS if set(e.needs) & out} - out
        if not more:
            return out
        out |= more


def configurations() -> list[tuple[str, list[str]]]:
    """(label, extensions on) in table order."""
    every = [e.name for e in EXTENSIONS if not e.opt_in]
    out = [('default', every)]
    out += [(f'default - {e.name}', [n for n in every if n not in _with_dependents(e.name)])
            for e in EXTENSIONS if not e.opt_in]
    # opt-in extensions (the safe profile's) are added to the default instead
    out += [(f'default + {e.name}', every + [e.name]) for e in EXTENSIONS if e.opt_in]
    out.append(('paper', []))
    out += [(f'paper + {e.name}', [e.name]) for e in EXTENSIONS]
    return out


def _shown(on: set[str], every: set[str]) -> str:
    """The extensions on, said against the default's (``every``)."""
    if on == every:
        return 'all'
    if not on:
        return 'none'
    if on > every:
        return 'all + ' + ', '.join(sorted(on - every))
    if len(on & every) > len(every) / 2:
        more = sorted(on - every)
        return 'all but ' + ', '.join(sorted(every - on)) + (' + ' + ', '.join(more)
                                                            if more else '')
    return ', '.join(sorted(on))


def folder(label: str) -> str:
    return label.replace(' - ', '_minus_').replace(' + ', '_plus_')


def table(rows: list[dict[str, Any]]) -> str:
    lines = ['| configuration | extensions on | method | solved | corrections | '
             'per obstacle median / max | sim time [s] | ms/correction median |',
             '|---|---|---|---|---|---|---|---|']
    for r in rows:
        s = r['stats']
        med, ms = s['per_obstacle_median'], s['ms_per_correction_median']
        lines.append(f'| {r["label"]} | {r["on"]} | {r["method"]} | {s["solved"]}/'
                     f'{s["sessions"]} | {s["corrections"]} | '
                     f'{"-" if med is None else f"{med:g}"} / {s["per_obstacle_max"]} | '
                     f'{s["sim_time_s"]:.0f} | {"-" if ms is None else f"{ms:.0f}"} |')
    return '\n'.join(lines)


def tables(records: dict[str, Any]) -> str:
    """One row per configuration, each method's figures side by side, from the sessions."""
    methods = records['methods']
    labels = list(dict.fromkeys(r['label'] for r in records['rows']))
    head = '| configuration |' + ''.join(
        f' {m}: solved | corrections | per obstacle max | sim time [s] |' for m in methods) + \
        f' ms/correction ({methods[0]}, median) |'
    lines = [head, '|---|' + '---|' * (4 * len(methods) + 1)]
    for label in labels:
        cells = []
        first_ms = None
        for m in methods:
            row = next((r for r in records['rows'] if r['label'] == label and r['method'] == m),
                       None)
            if row is None:
                cells += ['-'] * 4
                continue
            st = sessions.stats(row['runs'])
            if first_ms is None:
                first_ms = st['ms_per_correction_median']
            cells += [f'{st["solved"]}/{st["sessions"]}', str(st['corrections']),
                      str(st['per_obstacle_max']), f'{st["sim_time_s"]:.0f}']
        name = f'**{label}**' if label in ('default', 'paper') else label
        lines.append(f'| {name} | ' + ' | '.join(cells) +
                     f' | {"-" if first_ms is None else f"{first_ms:.0f}"} |')
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', default='out/ablation')
    ap.add_argument('--set', action='append', dest='sets')
    ap.add_argument('--method', action='append', dest='methods')
    ap.add_argument('--config', action='append', dest='configs',
                    help='only these configuration labels (default: all)')
    ap.add_argument('--gen-root', default=str(sessions.REPO / 'out' / 'gen'))
    ap.add_argument('--table', metavar='DIR', help='no runs: the table from DIR/ablation.json')
    ap.add_argument('--data', metavar='FILE',
                    help='also write the sessions with command, date and machine '
                         '(bench/data/NAME.json, for bench/tables.py)')
    args = ap.parse_args(argv)
    if args.table:
        data = json.loads((Path(args.table) / 'ablation.json').read_text())
        print(table(data['rows']))
        return 0
    out = Path(args.out)
    specs = args.sets or list(DEFAULT_SETS)
    methods = args.methods or ['joint', 'hand']
    files = [f for spec in specs for f in sessions.scenario_files(spec, Path(args.gen_root))]
    configs = [c for c in configurations() if not args.configs or c[0] in args.configs]
    every = default_extensions()
    rows = []
    t0 = time.perf_counter()
    total, done = len(configs) * len(methods) * len(files), 0
    for label, on in configs:
        chosen = settings(on)
        write_params(chosen, out / folder(label) / 'teaching.yaml',
                     f'# {label}: extensions on {list(chosen.extensions_on)}, optimizer '
                     f'{chosen.optimizer}\n')
        for method in methods:
            def progress(name: str, rec: dict[str, Any]) -> None:
                nonlocal done
                done += 1
                sys.stderr.write(f'\r{done}/{total} {time.perf_counter() - t0:6.0f} s '
                                 f'{label:<28} {method:<5} {name:<28}')
                sys.stderr.flush()
            recs = sessions.run_set(files, out / folder(label) / method / 'runs', method,
                                    chosen.optimizer, chosen.cost, chosen.sim, progress)
            on_set = set(chosen.extensions_on)
            shown = _shown(on_set, every)
            rows.append({'label': label, 'on': shown, 'extensions_on': sorted(on_set),
                         'method': method, 'optimizer': chosen.optimizer,
                         'stats': sessions.stats(list(recs.values())),
                         'runs': [sessions.slim(r) for r in recs.values()]})
            (out / 'ablation.json').write_text(json.dumps(
                {'sets': specs, 'methods': methods, 'rows': rows}, indent=1))
    sys.stderr.write('\n')
    print(table(rows))
    print(f'\n{len(files)} scenarios ({", ".join(specs)}) x {len(methods)} methods x '
          f'{len(configs)} configurations, one session at a time: '
          f'{time.perf_counter() - t0:.0f} s')
    if args.data:
        write_bench_data(args.data, {'sets': specs, 'methods': methods, 'rows': rows},
                         bench_command())
        print(f'records written to {args.data}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
