"""Result files of the benches (``bench/data/<name>.json``): the records a measured table is
computed from, with the command that made them, the date and the machine.

    {"name": ..., "command": "contact-path-teach experiment ...", "date": "2026-12-21",
     "machine": {"cpu": ..., "cores": 2, "system": ..., "python": ...}, "commit": ...,
     "records": [...] or {...}, ...}

``bench/tables.py`` renders the tables of docs/ from these files; its ``--check`` (a test)
fails when a table and its data disagree.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
from pathlib import Path
import platform
import shlex
import subprocess
import sys
from typing import Any

__all__ = ['DATA_DIR', 'bench_command', 'load_bench_data', 'machine', 'write_bench_data']

REPO = Path(__file__).resolve().parents[1]
DATA_DIR = REPO / 'bench' / 'data'


def machine() -> dict[str, Any]:
    """What the figures were measured on: CPU model, cores, OS, Python, and the load average
    when they were written (wall times and times per correction follow it)."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                cpu = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    try:
        load = round(os.getloadavg()[1], 1)    # the last 5 minutes: other jobs slow the times
    except OSError:
        load = None
    return {'cpu': cpu, 'cores': os.cpu_count(), 'system': platform.platform(terse=True),
            'python': platform.python_version(), 'load_5min': load}


def _commit() -> str | None:
    try:
        out = subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], cwd=REPO,
                             capture_output=True, text=True, timeout=10)
        dirty = subprocess.run(['git', 'status', '--porcelain', '--untracked-files=no'],
                               cwd=REPO, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    return out.stdout.strip() + ('+changes' if dirty.stdout.strip() else '')


def bench_command(argv: list[str] | None = None, program: str | None = None) -> str:
    """The command line that made the data: ``program`` (default: this script, relative to
    the repository) and its arguments."""
    argv = sys.argv if argv is None else argv
    if program is None:
        script = Path(argv[0]).resolve()
        try:
            program = 'python ' + str(script.relative_to(REPO))
        except ValueError:
            program = Path(argv[0]).name
    return ' '.join([program, *(shlex.quote(a) for a in argv[1:])])


def write_bench_data(path: str | Path, records: Any, command: str,
                     **extra: Any) -> Path:
    """Writes ``records`` with the meta data (command, date, machine, commit) to ``path``
    (atomically: a run that is stopped leaves the older file whole)."""
    path = Path(path)
    data = {'name': path.stem, 'command': command,
            'date': _dt.datetime.now(_dt.timezone.utc).date().isoformat(),
            'machine': machine(), 'commit': _commit(), **extra, 'records': records}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix('.json.tmp')
    tmp.write_text(json.dumps(data, indent=1, sort_keys=False) + '\n')
    tmp.replace(path)
    return path


def load_bench_data(path: str | Path) -> dict[str, Any]:
    """A result file; ValueError naming the file and the missing key when it is not one."""
    path = Path(path)
    data = json.loads(path.read_text())
    for key in ('command', 'date', 'machine', 'records'):
        if key not in data:
            raise ValueError(f'{path}: not a bench result file (no {key!r})')
    return data
