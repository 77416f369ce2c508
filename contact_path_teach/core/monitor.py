"""Contact detection on a stream of joint samples (method.md section 3): the contact_detector
node and the in-process loop both feed this one object, so both decide on the same samples.

Per sample: tau_c (core ContactTorque), threshold + debounce (ContactDetector: with the
windowed debounce, fast factor and low-passed channel when ``window``, ``fast_factor``,
``filter_*`` are given; SimParams.monitor_options), and on the
sample that confirms a contact its part and link (classify_contact). ``arm(from_ns)`` starts an
attempt: a fresh estimate and debounce, samples after ``from_ns`` only, at most one contact
(``one_per_attempt``), as the loop of method.md section 6 makes one contact per attempt.
``onset_ns`` is the stamp of the first sample of the run over the thresholds that confirmed
the contact: the start of the latency budget (docs/nodes.md, latency budget).
"""

from __future__ import annotations

import numpy as np

from contact_path_teach.core.contact import (
    PART_OBJECT,
    Contact,
    ContactDetector,
    ContactTorque,
    classify_contact,
)
from contact_path_teach.core.robot import ArmModel

__all__ = ['ContactMonitor']


class ContactMonitor:
    """Samples in, contacts out; see the module docstring."""

    def __init__(self, arm: ArmModel, thresholds: np.ndarray, debounce: int = 5,
                 estimator: str = 'inverse_dynamics', holds_object: bool | None = None,
                 one_per_attempt: bool = True, torque_source: str = 'joint_sensor',
                 window: int | None = None, fast_factor: float = 0.0,
                 filter_samples: float = 0.0, filter_factor: float = 0.0) -> None:
        self.arm = arm
        self.detector = ContactDetector(np.asarray(thresholds, float), debounce, window,
                                        fast_factor, filter_samples, filter_factor)
        self.residual = ContactTorque(arm, estimator, torque_source)
        self.holds_object = arm.held_object_length > 0 if holds_object is None \
            else bool(holds_object)
        self.one_per_attempt = one_per_attempt
        self.armed = not one_per_attempt
        self.armed_from = -1
        self.fired = False
        self.onset_ns: int | None = None       # first sample of the current run over threshold
        self.last_ns = -1                      # newest sample processed

    def arm_attempt(self, from_ns: int) -> None:
        """Watches the samples after ``from_ns`` [ns] with a fresh estimate and debounce."""
        self.armed = True
        self.armed_from = int(from_ns)
        self.fired = False
        self.onset_ns = None
        self.detector.reset()
        self.residual.reset()

    def disarm(self) -> None:
        self.armed = False
        self.onset_ns = None

    @property
    def pending(self) -> bool:
        """A run over the thresholds has begun and not yet confirmed or ended (the newest
        sample over a threshold, or the low-passed channel over its share of one: with the
        windowed debounce, samples over a threshold further back count but hold nothing)."""
        d = self.detector
        return self.armed and not self.fired and (d.run > 0 or d._filter_count > 0)

    def update(self, stamp_ns: int, theta: np.ndarray, dtheta: np.ndarray,
               tau_s: np.ndarray) -> Contact | None:
        """Feeds one sample (stamp [ns], rad, rad/s, N m); the Contact on the confirming one."""
        if not self.armed or (self.one_per_attempt and stamp_ns <= self.armed_from):
            return None
        self.last_ns = stamp_ns
        tau_c = self.residual.update(stamp_ns * 1e-9, theta, dtheta, tau_s)  # Eq. 1 (+ inertia)
        confirmed = self.detector.update(tau_c)
        count = self.detector.count
        if count == 1:
            self.onset_ns = stamp_ns
        elif count == 0:
            self.onset_ns = None
        if not confirmed:
            if not self.one_per_attempt and self.fired and \
                    np.all(np.abs(tau_c) <= self.detector.thresholds):
                self.fired = False                                  # free again: re-arm
            return None
        if self.fired:
            return None
        arm = self.arm
        est = classify_contact(arm, theta, tau_c, self.holds_object)
        name = 'held_object' if est.part == PART_OBJECT else arm.link_names[est.link_index - 1]
        contact = Contact(np.array(theta, float), tau_c.copy(), np.array(tau_s, float),
                          est.part, est.link_index, name, est.position, est.force,
                          stamp_ns * 1e-9)
        self.fired = True
        if self.one_per_attempt:
            self.armed = False
        return contact
