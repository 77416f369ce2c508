"""Pictures are real PNG images of the expected size, with content."""

import json

import numpy as np
import pytest

matplotlib = pytest.importorskip('matplotlib')
from matplotlib import image as mpimg  # noqa: E402

from contact_path_teach.cli import main  # noqa: E402


def _check_png(path, size=(800, 600)):
    img = mpimg.imread(path)
    assert (img.shape[1], img.shape[0]) == size, path
    assert img[..., :3].std() > 0.05, f'{path} looks blank'      # not a flat image


def test_run_report_folder_has_pictures(tmp_path):
    report = tmp_path / 'report.json'
    assert main(['run', 'config/scenarios/pattern04.yaml', '--report', str(report)]) == 0
    names = {p.name for p in tmp_path.iterdir()}
    assert {'paths.png', 'paths.svg', 'joint_cost.png', 'joint_cost.svg', 'body_cost.png',
            'body_cost.svg'} <= names
    for name in ('paths.png', 'joint_cost.png', 'body_cost.png'):
        _check_png(tmp_path / name)
    # plot again from the report alone
    out = tmp_path / 'again'
    assert main(['plot', str(report), '--out', str(out)]) == 0
    _check_png(out / 'paths.png')
    assert json.loads(report.read_text())['contacts'][0]['part'] == 'arm'


def test_hand_cost_picture(tmp_path):
    report = tmp_path / 'report.json'
    assert main(['run', 'config/scenarios/pattern01.yaml', '--report', str(report)]) == 0
    _check_png(tmp_path / 'hand_cost.png')
    img = mpimg.imread(tmp_path / 'hand_cost.png')[..., :3]
    # the magma colour map's bright end (g1 ~ 1, inside the obstacle) is in the picture
    assert np.any((img[..., 0] > 0.9) & (img[..., 1] > 0.85) & (img[..., 2] < 0.8))


def test_headless_render_of_final_run(tmp_path):
    import mujoco
    try:
        mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 8, 8).close()
    except Exception as exc:  # noqa: BLE001 - no GL back-end on this machine
        pytest.skip(f'no offscreen GL here: {exc}')
    report = tmp_path / 'report.json'
    assert main(['run', 'config/scenarios/pattern02.yaml', '--report', str(report),
                 '--render', '--no-plots']) == 0
    frame = mpimg.imread(tmp_path / 'final_run_050.png')
    assert frame.shape[:2] == (480, 640) and frame.std() > 0.05
    assert (tmp_path / 'final_run.gif').stat().st_size > 10_000


def test_viewer_without_display_says_so(monkeypatch, capsys):
    monkeypatch.delenv('DISPLAY', raising=False)
    monkeypatch.delenv('WAYLAND_DISPLAY', raising=False)
    assert main(['run', 'config/scenarios/pattern02.yaml', '--viewer']) == 2
    assert 'no display' in capsys.readouterr().err


def test_experiment_folder_has_boxplot_and_table(tmp_path):
    assert main(['experiment', '--out', str(tmp_path), '--method', 'joint',
                 '--scenarios', str(tmp_path / 'in'), '--workers', '1']) == 2   # no files
    (tmp_path / 'in').mkdir()
    for name in ('pattern02.yaml', 'pattern06.yaml'):
        (tmp_path / 'in' / name).write_text(open(f'config/scenarios/{name}').read())
    assert main(['experiment', '--out', str(tmp_path / 'exp'), '--method', 'joint',
                 '--scenarios', str(tmp_path / 'in'), '--workers', '1',
                 '--data', str(tmp_path / 'data.json')]) == 0
    out = tmp_path / 'exp'
    from contact_path_teach.bench_data import load_bench_data
    data = load_bench_data(tmp_path / 'data.json')       # the result file bench/tables.py reads
    assert data['command'].startswith('contact-path-teach experiment --out ')
    assert [r['scenario'] for r in data['records']] == ['pattern02', 'pattern06']
    assert all(len(r['optimization_ms']) == r['corrections'] for r in data['records'])
    _check_png(out / 'corrections_boxplot.png')
    img = mpimg.imread(out / 'success_table.png')
    assert img.shape[1] == 800 and img[..., :3].std() > 0.05
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['groups']['joint/batch-search']['successes'] == 2
    assert (out / 'plots' / 'pattern06_joint_batch-search' / 'paths.png').exists()
