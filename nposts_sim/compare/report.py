"""Comparison report: report.json, report.md, PNG plots and an overlay bag.

``write_report(out_dir, report, t, measured, simulated, meta)`` where ``report`` is the dict
of :func:`nposts_sim.compare.metrics.compute_report` / ``compare_arms`` and ``t`` (n,),
``measured``/``simulated`` (n, n_posts) SI (rad; a strut vehicle's travel in m, shown in mm)
are the aligned signals it was computed from;
``layout`` (a RigLayout, default the default rig's) gives the arms' grid and joint names.

Files written in ``out_dir``:

* ``report.json``  the report dict plus ``meta`` (NaN written as null)
* ``report.md``    tables per arm and overall (units in the headers), definitions, notes
* ``arms.png``     measured vs simulated angle per arm, 2 rows (left / right side) x the
                   stations (columns, front to rear), in the manner of the paper's Figures 14/16/18/20
* ``arms_error.png`` simulated - measured per arm, same grid
* ``comparison_bag/`` rosbag2 (mcap) with /lab/road_arm_states (measured) and
                   /vehicle/road_arm_states (simulated) for Foxglove / PlotJuggler overlays

Plots use matplotlib's Agg canvas directly (no pyplot, no global backend change).
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from nposts_sim.compare.metrics import metric_keys
from nposts_sim.rig.layout import rig_layout
from nposts_sim.errors import InputError
from nposts_sim.io.bags import TOPICS, RigBagWriter

__all__ = ['write_report', 'METRIC_HEADERS', 'metric_headers']

METRIC_HEADERS = {
    'rms_error_deg': 'RMS error (deg)',
    'offset_deg': 'Offset, mean sim - meas (deg)',
    'dynamic_rms_error_deg': 'Dynamic RMS error (deg)',
    'peak_error_deg': 'Peak error (deg)',
    'magnitude_difference_pct': 'Magnitude difference (%)',
    'phase_lag_deg': 'Phase lag, sim behind meas (deg)',
    'correlation': 'Correlation r (-)',
}
# unit -> (report title, axis label, what is compared, plot title)
WHAT = {'deg': ('Road-arm', 'arm angle', 'arms', 'Road-arm angle'),
        'mm': ('Strut travel', 'strut travel', 'struts', 'Strut travel')}


def metric_headers(unit: str = 'deg') -> dict:
    """Metric key -> column header in ``unit`` ('deg': road arms, 'mm': struts)."""
    return {k: h.replace('(deg)', f'({unit})') if k != 'phase_lag_deg' else h
            for k, h in zip(metric_keys(unit), METRIC_HEADERS.values())}


def _unit(report: dict) -> str:
    return report.get('analysis', {}).get('unit', 'deg')

DEFINITIONS = """\
- RMS error, peak error, correlation: over every valid (non-NaN) sample of the aligned record.
- Offset: the mean of sim - meas (the static part: a different rest angle); dynamic RMS error:
  the RMS of the error about that mean, so RMS^2 = offset^2 + dynamic^2. Overall offset: the
  RMS of the arms' offsets (sample-weighted), so the same identity holds overall.
- Steady-state window: harmonic runs from the end of the 3 s ramp-up to the start of the 3 s
  ramp-down; ramps: the whole record. Harmonic cycles are whole excitation periods from the
  window start; a cycle's amplitude is half its peak-to-peak value.
- Magnitude difference (the paper's "average difference in magnitude"): mean over the cycles
  of |A_sim - A_meas| / A_meas x 100; overall: mean over arms.
- Phase lag: arg(C_meas) - arg(C_sim) of the single-frequency Fourier coefficients at the
  excitation frequency over the whole cycles, wrapped to (-180, 180]; positive = simulation
  lags; overall: circular mean over arms; not defined for ramps.
- Left/right asymmetry: mean over stations of |A_L - A_R| / mean(A_L, A_R) x 100 from each
  arm's mean cycle amplitude.
"""


def _clean(x: Any) -> Any:
    """JSON-safe copy: NaN/inf -> None, numpy scalars/arrays -> Python."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(float(x)) else None
    if isinstance(x, (str, int, bool)) or x is None:
        return x
    if isinstance(x, Path):
        return str(x)
    return str(x)


def _fmt(v: Any, digits: int = 3) -> str:
    if v is None:
        return 'n/a'
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    if not math.isfinite(f):
        return 'n/a'
    return f'{f:.{digits}f}'


def _check(report: dict) -> None:
    for key in ('overall', 'arms', 'left_right_asymmetry_pct'):
        if key not in report:
            raise InputError(f'report dict lacks the key {key!r}')
    missing = [k for k in metric_keys(_unit(report)) if k not in report['overall']]
    if missing:
        raise InputError(f'report["overall"] lacks {missing}')


def _markdown(report: dict, meta: dict, files: dict) -> str:
    unit = _unit(report)
    keys, headers = metric_keys(unit), metric_headers(unit)
    lines = [f'# {WHAT[unit][0]} comparison: measured vs simulated', '']
    if meta:
        lines += ['| item | value |', '|---|---|']
        lines += [f'| {k} | {v} |' for k, v in meta.items()]
        lines.append('')
    ana = report.get('analysis', {})
    if ana:
        win = ana.get('window_s')
        lines += ['| analysis | value |', '|---|---|',
                  f"| excitation | {ana.get('kind')} |",
                  f"| frequency (Hz) | {_fmt(ana.get('frequency_hz'))} |",
                  f"| steady window (s) | {_fmt(win[0]) + ' .. ' + _fmt(win[1]) if win else 'n/a'} |",
                  f"| cycles | {ana.get('n_cycles')} |",
                  f"| samples | {ana.get('n_samples')} |", '']
    head = '| | ' + ' | '.join(headers[k] for k in keys) + ' |'
    sep = '|---|' + '---:|' * len(keys)
    lines += ['## Overall', '', head, sep,
              f'| all {WHAT[unit][2]} | ' + ' | '.join(_fmt(report['overall'][k]) for k in keys)
              + ' |', '']
    amp = ana.get(f'mean_amplitude_{unit}', {})
    lines += [f'## Per {WHAT[unit][2][:-1]}', '',
              head[:-1] + f'| Amplitude meas ({unit}) | Amplitude sim ({unit}) |',
              sep + '---:|---:|']
    for lab, m in report['arms'].items():
        lines.append(f'| {lab} | ' + ' | '.join(_fmt(m.get(k)) for k in keys) + ' | '
                     + _fmt(amp.get('measured', {}).get(lab)) + ' | '
                     + _fmt(amp.get('model', {}).get(lab)) + ' |')
    lr = report['left_right_asymmetry_pct']
    lines += ['', '## Left/right asymmetry', '', '| | asymmetry (%) |', '|---|---:|',
              f"| measured | {_fmt(lr.get('measured'))} |",
              f"| model | {_fmt(lr.get('model'))} |", '',
              '## Definitions', '', DEFINITIONS]
    notes = report.get('notes') or []
    if notes:
        lines += ['## Notes', ''] + [f'- {n}' for n in notes] + ['']
    lines += ['## Files', '']
    lines += [f'- `{Path(p).name}`: {what}' for what, p in files.items()]
    lines += ['', '![measured vs simulated](arms.png)', '']
    return '\n'.join(lines)


def _plot(path: Path, t, measured, simulated, report: dict, error: bool, lay) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(18, 6.5), layout='constrained')
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, lay.stations_per_side, sharex=True, sharey=True, squeeze=False)
    win = report.get('analysis', {}).get('window_s')
    unit = _unit(report)
    me, si, err = (lay.display(x)[0] for x in (measured, simulated, simulated - measured))
    for j, lab in enumerate(lay.post_order):
        row, col = int(lay.side[j]), int(lay.station[j])
        ax = axes[row, col]
        if error:
            ax.plot(t, err[:, j], color='tab:purple', lw=0.8)
            ax.axhline(0.0, color='0.5', lw=0.5)
        else:
            ax.plot(t, me[:, j], color='k', lw=0.9, label='measured')
            ax.plot(t, si[:, j], color='tab:red', lw=0.9, ls='--',
                    label='simulated')
        if win:
            ax.axvspan(win[0], win[1], color='tab:blue', alpha=0.06, lw=0)
        m = report['arms'].get(lab, {})
        ax.set_title(f"{lab}  rms {_fmt(m.get(f'rms_error_{unit}'), 2)} {unit}, "
                     f"mag {_fmt(m.get('magnitude_difference_pct'), 1)} %", fontsize=8)
        ax.grid(True, lw=0.3)
        if col == 0:
            ax.set_ylabel(('sim - meas' if error else WHAT[unit][1]) + f' ({unit})')
        if row == 1:
            ax.set_xlabel('time (s)')
    if not error:
        axes[0, 0].legend(fontsize=7, loc='best')
    fig.suptitle(f'{WHAT[unit][3]} ' + ('error, simulated - measured' if error
                                      else 'measured vs simulated')
                 + f' (top: left {lay.span(0)}, bottom: right {lay.span(1)})')
    fig.savefig(path, dpi=110)


def _is_our_bag(p: Path) -> bool:
    return p.is_dir() and (p / 'metadata.yaml').exists() and all(
        x.suffix in ('.mcap', '.db3', '.yaml') for x in p.iterdir())


def write_report(out_dir, report_dict: dict, t, measured, simulated,
                 meta: dict | None = None, *, bag: bool = True, layout=None) -> dict[str, Path]:
    """Write the report files (see the module docstring); returns name -> path."""
    lay = rig_layout() if layout is None else layout
    _check(report_dict)
    out = Path(out_dir)
    t = np.asarray(t, dtype=np.float64).ravel()
    M = np.asarray(measured, dtype=np.float64)
    S = np.asarray(simulated, dtype=np.float64)
    n = lay.n_posts
    if M.shape != (t.size, n) or S.shape != (t.size, n):
        raise InputError(f'measured {M.shape} and simulated {S.shape} must be ({t.size}, {n})')
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f'cannot create report directory {out}: {err}') from err
    meta = dict(meta or {})
    files = {'report (JSON)': out / 'report.json', 'report (Markdown)': out / 'report.md',
             'measured vs simulated plot': out / 'arms.png',
             'error plot': out / 'arms_error.png'}
    if bag:
        files['overlay bag (/lab/road_arm_states, /vehicle/road_arm_states)'] = \
            out / 'comparison_bag'
    doc = dict(report_dict)
    doc['meta'] = meta
    files['report (JSON)'].write_text(json.dumps(_clean(doc), indent=2, allow_nan=False) + '\n',
                                      encoding='utf-8')
    _plot(files['measured vs simulated plot'], t, M, S, report_dict, error=False, lay=lay)
    _plot(files['error plot'], t, M, S, report_dict, error=True, lay=lay)
    if bag:
        bp = out / 'comparison_bag'
        if bp.exists():
            if not _is_our_bag(bp):
                raise InputError(f'{bp} exists and is not a bag written by a previous report; '
                                 'not overwriting')
            shutil.rmtree(bp)
        arm_names = lay.arm_joints
        with RigBagWriter(bp, 'mcap') as w:
            for i in range(t.size):
                w.write_joint_state(TOPICS['lab_arms'], t[i], arm_names, M[i])
                w.write_joint_state(TOPICS['arms'], t[i], arm_names, S[i])
    files['report (Markdown)'].write_text(_markdown(report_dict, meta, files), encoding='utf-8')
    return {'json': files['report (JSON)'], 'markdown': files['report (Markdown)'],
            'plot': files['measured vs simulated plot'], 'error_plot': files['error plot'],
            **({'bag': out / 'comparison_bag'} if bag else {})}
