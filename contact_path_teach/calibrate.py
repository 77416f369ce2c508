"""Contact thresholds from a free-motion run, for a real cell (README, On a real arm).

``contact-path-teach thresholds BAG`` reads a recorded session (joint_states,
robot_description, follow_state), computes tau_c of every sample while the arm followed a
path (follow_state FOLLOWING) with the contact detector's own estimate (core ContactTorque,
``--estimator``, ``--effort-gain``), and prints per joint the largest |tau_c| and the
thresholds ``--margin`` times above it. Record it with no obstacle in reach, over the paths and
speeds the cell will teach: what free motion leaves in tau_c (model error, friction, sensor
noise) is what the thresholds must stay above.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

from contact_path_teach.core.contact import ContactTorque
from contact_path_teach.core.errors import ContactPathTeachError

__all__ = ['free_motion_residual']


def free_motion_residual(bag: str | Path, estimator: str = 'inverse_dynamics',
                         effort_gain: Sequence[float] = (1.0,),
                         attempts: Sequence[int] | None = None) -> dict[str, Any]:
    """Largest |tau_c| per joint [N m] over the samples while following (``attempts``: only
    those attempts, e.g. the ones that reached the goal); also the sample count."""
    from contact_path_teach.bag import read_bag
    from contact_path_teach.nodes.common import (
        JointStateReader,
        MessageError,
        arm_from_description,
        stamp_to_ns,
    )
    messages = read_bag(bag)
    description = next((m.data for t, _, _, m in messages if t == '/robot_description'), None)
    if description is None:
        raise ContactPathTeachError(f'{bag}: no robot_description recorded')
    arm = arm_from_description(description)
    reader = JointStateReader(arm.joint_names)
    gain = np.asarray(effort_gain, float)
    # the following windows, by stamp: from a FOLLOWING state to the next state that is not
    states = sorted(((stamp_to_ns(m.header.stamp), m.state_name, m.attempt)
                     for t, _, _, m in messages if t == '/follow_state'), key=lambda s: s[0])
    windows = []
    for stamp, name, attempt in states:
        if name == 'FOLLOWING' and (not windows or windows[-1][2] is not None):
            if attempts is None or attempt in attempts:
                windows.append([stamp, attempt, None])
        elif name != 'FOLLOWING' and windows and windows[-1][2] is None:
            windows[-1][2] = stamp
    joint_states = sorted(((stamp_to_ns(m.header.stamp), m) for t, _, _, m in messages
                           if t == '/joint_states'), key=lambda s: s[0])
    peak = np.zeros(len(arm.joint_names))
    samples = 0
    for start_ns, _, end_ns in windows:
        residual = ContactTorque(arm, estimator)
        last = start_ns
        for stamp, msg in joint_states:
            if stamp <= last or (end_ns is not None and stamp > end_ns):
                continue
            last = stamp
            try:
                q, qd, tau = reader.read(msg)
            except MessageError:
                continue
            qd = np.zeros_like(q) if qd is None else qd
            tau_c = residual.update(stamp * 1e-9, q, qd, tau * gain)
            peak = np.maximum(peak, np.abs(tau_c))
            samples += 1
    if samples == 0:
        raise ContactPathTeachError(f'{bag}: no joint_states while following')
    return {'joint_names': list(arm.joint_names), 'max_abs_tau_c': peak.tolist(),
            'samples': samples, 'estimator': estimator}
