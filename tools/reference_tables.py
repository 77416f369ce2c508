"""The reference tables of docs/ written from the code: node parameters, launch arguments,
the extensions of the method.

    python tools/reference_tables.py            # rewrite the tables in docs/*.md
    python tools/reference_tables.py --check    # exit 1 naming each table that differs

A table sits between ``<!-- ref:NAME -->`` and ``<!-- /ref -->``. NAME is a node (its
parameters), ``launch`` (launch/teaching.launch.py's arguments, launch_table.py) or
``extensions`` (profiles.py: each extension and the settings that switch it off or on) or
``cli`` (every sub-command of ``contact-path-teach`` and its arguments, from cli.py's parser).

For a node's table the node is constructed once in its own rclpy Context (sim_bridge on a
built-in pattern, the recorder on a bag folder in a temporary directory) while its calls of
``nodes.common.declare`` are recorded: name, type, default, description (with the unit) and
allowed range, what ``ros2 param describe`` shows, so the tables cannot drift from the code.
"""

from __future__ import annotations

import argparse
from functools import lru_cache
import importlib
import math
import os
from pathlib import Path
import re
import sys
import tempfile
from typing import Any

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / 'docs'
END = '<!-- /ref -->'

# node name -> (module, class, parameters it needs to start here)
NODES = {
    'sim_bridge': ('contact_path_teach.nodes.sim_bridge', 'SimBridge',
                   {'scenario': str(REPO / 'config' / 'scenarios' / 'pattern01.yaml'),
                    'real_time_factor': 0.0}),
    'contact_detector': ('contact_path_teach.nodes.contact_detector', 'ContactDetectorNode', {}),
    'planner': ('contact_path_teach.nodes.planner', 'PlannerNode', {}),
    'follower': ('contact_path_teach.nodes.follower', 'FollowerNode', {}),
    'teach': ('contact_path_teach.nodes.teach', 'TeachNode', {}),
    'recorder': ('contact_path_teach.nodes.recorder', 'RecorderNode', {'bag_path': None}),
}


@lru_cache(maxsize=None)
def declared(node: str) -> tuple[dict[str, Any], ...]:
    """Every parameter ``node`` declares through ``declare``, in order: its name and default
    (as declared), and from the node's own ParameterDescriptor (what ``ros2 param describe``
    shows) its description, allowed values (``additional_constraints``) and read-only flag."""
    # the node only declares its parameters: no discovery beyond this machine
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    import rclpy
    from rclpy.parameter import Parameter
    module_name, class_name, needs = NODES[node]
    module = importlib.import_module(module_name)
    original = module.declare
    calls: list[dict[str, Any]] = []

    def recording(n, name, default, description, read_only=True, allowed=None):
        calls.append({'name': name, 'default': default})
        return original(n, name, default, description, read_only=read_only, allowed=allowed)

    context = rclpy.Context()
    rclpy.init(context=context, args=[])
    module.declare = recording
    try:
        with tempfile.TemporaryDirectory() as tmp:
            overrides = [Parameter(k, value=str(Path(tmp) / 'bag') if v is None else v)
                         for k, v in needs.items()]
            instance = getattr(module, class_name)(context=context,
                                                   parameter_overrides=overrides)
            descriptors = instance.describe_parameters([c['name'] for c in calls])
            instance.destroy_node()
        for call, d in zip(calls, descriptors):
            call.update(description=d.description, allowed=d.additional_constraints,
                        read_only=d.read_only)
    finally:
        module.declare = original
        rclpy.try_shutdown(context=context)
    return tuple(calls)


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        if math.isclose(value, math.pi / 6, rel_tol=1e-9):
            return '0.5236 (pi/6)'
        if math.isclose(value, math.pi / 18, rel_tol=1e-9):
            return '0.1745 (pi/18)'
        return f'{value:g}'
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(_value(v) for v in value) + ']'
    if value == '':
        return "''"
    return str(value)


def _type(value: Any) -> str:
    if isinstance(value, (list, tuple)):
        inner = _type(value[0]) if value else 'double'
        return f'{inner}[]'
    return {bool: 'bool', int: 'int', float: 'double', str: 'string'}[type(value)]


def _cell(text: str) -> str:
    return text.replace('|', '\\|').replace('\n', ' ').replace('<', '&lt;').replace('>', '&gt;')


def node_table(node: str) -> str:
    lines = ['| parameter | type | default | description (unit) | allowed |',
             '|---|---|---|---|---|']
    for p in declared(node):
        writable = '' if p['read_only'] else ' (ros2 param set: takes effect while running)'
        lines.append(f'| `{p["name"]}` | {_type(p["default"])} | `{_value(p["default"])}` | '
                     f'{_cell(p["description"])}{writable} | {_cell(p["allowed"]) or "any"} |')
    return '\n'.join(lines)


def launch_table() -> str:
    from contact_path_teach.launch_table import LAUNCH_ARGUMENTS
    lines = ['| argument | default | description |', '|---|---|---|']
    for name, (default, description) in LAUNCH_ARGUMENTS.items():
        lines.append(f'| `{name}` | `{default or chr(39) * 2}` | {_cell(description)} |')
    return '\n'.join(lines)


def extensions_table() -> str:
    from contact_path_teach.profiles import EXTENSIONS, PROFILES, profile

    def settings(values: dict[str, Any] | None) -> str:
        return ', '.join(f'`{k.split(".")[-1]}: {_value(v)}`' for k, v in (values or {}).items())
    on_in = {name: set(profile(name).extensions_on) for name in PROFILES}
    lines = ['| extension | what | off (as in the paper) | on | on in the profiles | works '
             'through |', '|---|---|---|---|---|---|']
    for e in EXTENSIONS:
        profiles = ', '.join(n for n in PROFILES if e.name in on_in[n]) or '-'
        lines.append(f'| `{e.name}`{" (opt-in)" if e.opt_in else ""} | {_cell(e.what)} | '
                     f'{settings(e.off)} | {settings(e.on) or "as in config/teaching.yaml"} | '
                     f'{profiles} | {", ".join(e.needs) or "-"} |')
    return '\n'.join(lines)


def cli_tables() -> str:
    """Per sub-command of ``contact-path-teach``: what it does and each argument."""
    import argparse as ap

    from contact_path_teach.cli import build_parser
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, ap._SubParsersAction))
    helps = {c.dest: c.help for c in sub._choices_actions}
    out = []
    for name, command in sub.choices.items():
        out += [f'### {name}', '', f'{helps.get(name, "")}.', '',
                '| argument | default | description |', '|---|---|---|']
        for a in command._actions:
            if isinstance(a, ap._HelpAction):
                continue
            flag = ', '.join(a.option_strings) or a.dest
            if a.choices:
                flag += ' {' + ','.join(str(c) for c in a.choices) + '}'
            elif a.option_strings and a.nargs != 0:
                flag += f' {a.metavar or a.dest.upper()}'
            default = '' if a.default in (None, False, ap.SUPPRESS) or a.nargs == 0 \
                else f'`{_value(a.default)}`'
            what = _cell(a.help or '') if a.help != ap.SUPPRESS else ''
            out.append(f'| `{flag}` | {default} | {what} |')
        out.append('')
    return '\n'.join(out).rstrip()


def table(name: str, page: Path) -> str:
    if name == 'cli':
        return cli_tables()
    if name == 'launch':
        return launch_table()
    if name == 'extensions':
        return extensions_table()
    if name in NODES:
        return node_table(name)
    raise KeyError(f'{page}: unknown reference table {name!r} (one of cli, launch, extensions, '
                   f'{", ".join(NODES)})')


MARKER = re.compile(r'^<!-- ref:(\w+) -->$', re.M)


def render(text: str, page: Path) -> str:
    """``text`` with every reference table written anew (a marker counts only on a line of
    its own: a page may quote the syntax)."""
    out, pos = [], 0
    for m in MARKER.finditer(text):
        end = text.find('\n' + END, m.end())
        if end < 0:
            raise ValueError(f'{page}: reference table {m.group(1)!r} has no {END}')
        out += [text[pos:m.end()], '\n', table(m.group(1), page), '\n']
        pos = end + 1
    out.append(text[pos:])
    return ''.join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--check', action='store_true',
                    help='write nothing; exit 1 if a table differs from the code')
    ap.add_argument('--docs', default=str(DOCS))
    args = ap.parse_args(argv)
    differ = []
    for page in sorted(Path(args.docs).glob('*.md')):
        text = page.read_text()
        if not MARKER.search(text):
            continue
        fresh = render(text, page)
        if fresh == text:
            continue
        if args.check:
            differ.append(page)
            print(f'{page}: reference tables differ from the code')
        else:
            page.write_text(fresh)
            print(f'reference tables written: {page}')
    if differ:
        print('re-write them with: python tools/reference_tables.py', file=sys.stderr)
    return 1 if differ else 0


if __name__ == '__main__':
    sys.exit(main())
