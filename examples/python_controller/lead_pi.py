"""A PI controller with a phase lead on the measurement, for hilnet's magnetic
bearing, in SI units: position in metres in, coil currents in amperes out.

It is the structure of Salvatore (1998) eq. (3.12) written as a user would
write their own law (the lead acts on the measurement, so a reference step
does not kick the derivative). hilnet calls, per controller process:

    LeadPI(params, plant)              once, and again for new parameters
    step(t_s, y, r, seq) -> commands   every sample; y, r numpy arrays in SI
    reset(t_s, y, r, applied, seq)     when it takes control (start, swap)
    on_parameters(params) -> bool      live tuning: True keeps this object
"""
import math

import numpy as np

KNOWN = {"kp_a_per_m", "ki_a_per_m_s", "lead_zero_hz", "lead_pole_hz"}


def clamp(value, limit):
    # np.clip on a scalar costs microseconds; this, a fraction of one.
    return -limit if value < -limit else limit if value > limit else value


class LeadPI:
    def __init__(self, params, plant):
        self.period_s = 1.0 / plant["sample_rate_hz"]
        commands = plant["commands"]
        if len(commands) != 2 or plant["measurements"][0]["unit"] != "m":
            raise ValueError("LeadPI drives a bearing: one position in m, two coil currents")
        self.bias_a = np.array([c["operating"] for c in commands])
        # Anti-windup: the differential current never needs more than a coil's
        # whole range (hilnet clamps each coil to its limits).
        self.limit_a = max(c["max"] - c["min"] for c in commands)
        self._read(params)
        self.lead_in = self.lead_out = 0.0
        self.integral_a = 0.0
        self.error_prev = 0.0
        self.last_seq = None  # the last sample stepped on

    def _read(self, params):
        unknown = set(params) - KNOWN
        if unknown:
            raise ValueError(f"unknown parameter(s) {sorted(unknown)}, expected {sorted(KNOWN)}")
        self.kp = float(params["kp_a_per_m"])
        self.ki = float(params["ki_a_per_m_s"])
        if self.kp <= 0 or self.ki < 0:
            raise ValueError("kp_a_per_m must be > 0 and ki_a_per_m_s >= 0")
        nyquist_hz = 0.5 / self.period_s
        zero_hz, pole_hz = float(params["lead_zero_hz"]), float(params["lead_pole_hz"])
        if not 0 < zero_hz < pole_hz < nyquist_hz:
            raise ValueError(f"need 0 < lead_zero_hz < lead_pole_hz < {nyquist_hz} Hz")
        # Matched pole-zero map, unit gain at DC.
        self.zero = math.exp(-2 * math.pi * zero_hz * self.period_s)
        self.pole = math.exp(-2 * math.pi * pole_hz * self.period_s)
        self.lead_gain = (1 - self.pole) / (1 - self.zero)

    def _lead_from(self, seq, y):
        # A loop that was late in real time skips samples: the lead's
        # difference would then span several. Restart it at rest on the
        # measurement instead of kicking.
        if self.last_seq is None or seq != self.last_seq + 1:
            self.lead_in = self.lead_out = y
        return self.pole * self.lead_out + self.lead_gain * (y - self.zero * self.lead_in)

    def reset(self, t_s, y, r, applied, seq):
        # Taking control: the integral is set so that this sample's step gives
        # what the plant applies now, and the old controller's loop continues.
        # A shadow's lead is warm from its steps on the measurements.
        lead = self._lead_from(seq, y[0])
        if self.last_seq is None:
            self.error_prev = r[0] - y[0]
        applied_a = 0.5 * (applied[1] - applied[0]) if len(applied) == 2 else 0.0
        integral_after_step = applied_a - self.kp * (r[0] - lead)
        self.integral_a = clamp(integral_after_step - self.ki * self.period_s * self.error_prev, self.limit_a)

    def step(self, t_s, y, r, seq):
        y0 = float(y[0])
        lead = self._lead_from(seq, y0)
        self.lead_in, self.lead_out, self.last_seq = y0, lead, seq
        error = r[0] - lead
        self.integral_a = clamp(self.integral_a + self.ki * self.period_s * self.error_prev, self.limit_a)
        self.error_prev = error
        di = clamp(self.kp * error + self.integral_a, self.limit_a)
        return self.bias_a + np.array([-di, di])

    def on_parameters(self, params):
        self._read(params)  # the state stays: a new gain acts from this sample on
        return True
