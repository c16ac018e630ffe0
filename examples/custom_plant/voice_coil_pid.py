"""A PID for the voice-coil stage of voice_coil.cc, in SI units: the
encoder's position in metres in, the coil current in amperes out.

The derivative acts on the measurement through a first-order filter (a
reference step does not kick it, the encoder's 0.1 um steps do not ring it),
and the integral stops while the current is at its limit. The gains place the
closed loop near 40 Hz: kp = m wn^2 / Kf, kd = 2 zeta m wn / Kf.
"""
import math

import numpy as np

KNOWN = {"kp_a_per_m", "ki_a_per_m_s", "kd_a_s_per_m", "derivative_filter_hz"}


class VoiceCoilPid:
    def __init__(self, params, plant):
        if plant["plant"] != "voice_coil":
            raise ValueError(f"VoiceCoilPid drives the voice_coil plant, not {plant['plant']}")
        self.period_s = 1.0 / plant["sample_rate_hz"]
        self.limit_a = plant["commands"][0]["max"]
        self._read(params)
        self.integral_a = 0.0
        self.y_prev = None
        self.rate_m_per_s = 0.0

    def _read(self, params):
        unknown = set(params) - KNOWN
        if unknown:
            raise ValueError(f"unknown parameter(s) {sorted(unknown)}, expected {sorted(KNOWN)}")
        self.kp = float(params["kp_a_per_m"])
        self.ki = float(params["ki_a_per_m_s"])
        self.kd = float(params["kd_a_s_per_m"])
        filter_hz = float(params["derivative_filter_hz"])
        if self.kp <= 0 or self.ki < 0 or self.kd < 0 or not 0 < filter_hz < 0.5 / self.period_s:
            raise ValueError("need kp > 0, ki >= 0, kd >= 0 and 0 < derivative_filter_hz < Nyquist")
        self.alpha = math.exp(-2 * math.pi * filter_hz * self.period_s)

    def reset(self, t_s, y, r, applied, seq):
        # Taking control: continue from the current the plant applies now.
        self.y_prev = float(y[0])
        self.rate_m_per_s = 0.0
        applied_a = float(applied[0]) if len(applied) else 0.0
        self.integral_a = applied_a - self.kp * (r[0] - y[0])

    def step(self, t_s, y, r, seq):
        y0 = float(y[0])
        if self.y_prev is None:
            self.y_prev = y0
        self.rate_m_per_s = self.alpha * self.rate_m_per_s + (1 - self.alpha) * (y0 - self.y_prev) / self.period_s
        self.y_prev = y0
        error = r[0] - y0
        current_a = self.kp * error + self.integral_a - self.kd * self.rate_m_per_s
        if abs(current_a) < self.limit_a:  # anti-windup: integrate only off the limit
            self.integral_a += self.ki * self.period_s * error
        return np.array([min(max(current_a, -self.limit_a), self.limit_a)])

    def on_parameters(self, params):
        self._read(params)
        return True
