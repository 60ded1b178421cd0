"""Time responses of several bodies (issue 12, step 6, in part): impulse and transient by modal
superposition, loads on any body.

References: the static response (an independent K solve) reached by a step load once the transients have
decayed; the frequency response sampled by a long harmonic load (steady state); the impulse response as the
derivative of the step response.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import mountlab
from mountlab.model.elements import KelvinVoigt
from mountlab.model.system import Excitation
from mountlab.signals import LoadHistory
from test_multibody_assembly import _hydraulic, _two_body


def _system(body: str | None = None) -> mountlab.System:
    engine = (KelvinVoigt(k=2.0e5, c=600.0), KelvinVoigt(k=2.0e5, c=600.0), _hydraulic())
    system = _two_body(engine=engine)
    return dataclasses.replace(system, excitation=Excitation(force=np.array([0.0, 0.3, 1.0]), body=body))


@pytest.mark.parametrize("body", [None, "subframe"])
def test_step_load_settles_at_the_static_response(body: str | None) -> None:
    system = _system(body)
    # A load ramped up over 0.05 s and held for 12 s: the slowest mode (ζ ω ≈ 1.3 1/s here) has decayed by
    # e^-15 ≈ 3e-7 at the end; the static response (K solve) is reached to 1e-6 of its largest component.
    t = np.linspace(0.0, 12.0, 24001)
    ramp = np.clip(t / 0.05, 0.0, 1.0)
    load = np.outer(ramp, system.excitation.generalized)
    result = mountlab.transient(system, LoadHistory(t, load), "mechanical")
    static = mountlab.static(system).body_displacements
    assert result.body_responses.shape == (t.size, 2, 6)
    assert np.max(np.abs(result.body_responses[-1] - static)) < 1e-6 * np.max(np.abs(static))
    np.testing.assert_array_equal(result.response, result.body_responses[:, 0])


def test_impulse_is_the_derivative_of_the_step_response() -> None:
    # h(t) = d/dt of the unit step response for a linear system. The step is ramped over one sample, so
    # s' is h averaged over the last sample, and the forward difference (s[k+1] - s[k])/dt is h averaged
    # with a triangle of half-width dt centred on t_k: error about dt^2 h''/12 = (w dt)^2/12 |h|, 1e-3 |h|
    # at the highest body mode (near 160 Hz, w dt = 0.1); the test allows 2e-3 of max |h|.
    system = _system("subframe")
    dt = 1e-4
    t = np.arange(0.0, 0.3 + dt / 2, dt)
    step = np.outer(np.minimum(t / dt, 1.0), system.excitation.generalized)
    s = mountlab.transient(system, LoadHistory(t, step), "mechanical").body_responses
    h = mountlab.impulse(system, 0.3, dt, "mechanical").body_responses
    derivative = (s[2:] - s[1:-1]) / dt  # at t[1:-1]
    assert np.max(np.abs(derivative - h[1:-1])) < 2e-3 * np.max(np.abs(h))
