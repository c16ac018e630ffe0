# Thesis Figs. 3-12, 4-7, 5-8, 5-14, 5-16: a 40 Hz, 50 um sine with 0, 100 and
# 400 g added to the target, for every bearing controller.
# The lead-lag's +100 g change is 5.3 % here, about 8 % on the hardware
# (Fig. 3-12); `mechanisms` runs it again with each plant mechanism the thesis
# names but does not quantify, at the bounds of what its text allows, so a
# reader sees which one moves the figure (metrics.mechanisms, mechanisms.csv).
#   ./hilnet run deploy/scenarios/bearing_sine_mass.yaml --out runs/mass
study: sine_mass
scenario: bearing_sine_mass
description: "40 Hz, 50 um sine with added mass, every bearing controller"
base: bearing_step_lockstep.yaml
controllers: [leadlag_3_12, feedback_linearization_4_10, sliding_mass, sliding_mass_actuator_inside,
              sliding_mass_actuator_outside]
added_mass_g: [0, 100, 400]
amplitude_m: 50e-6
frequency_hz: 40
settle_s: 0.5
set:
  duration_s: 1.0
mechanisms:
  controller: leadlag_3_12
  added_mass_g: [0, 100]          # (at +400 g the lead-lag touches a face)
  variants:
    # The first structural mode, "about 270 Hz" (§2.5, §5.4.1), damping and
    # participation not stated: as modelled (zeta 0.02, participation 0.05),
    # then lightly and heavily damped, and 20 % lower (a Rayleigh estimate).
    - {name: mode_270hz, set: {bearing.structural_mode.enabled: true}}
    - {name: mode_270hz_zeta_0p005, set: {bearing.structural_mode.enabled: true, bearing.structural_mode.damping_ratio: 0.005}}
    - {name: mode_270hz_zeta_0p1, set: {bearing.structural_mode.enabled: true, bearing.structural_mode.damping_ratio: 0.1}}
    - {name: mode_216hz, set: {bearing.structural_mode.enabled: true, bearing.structural_mode.frequency_hz: 216}}
    # The amplifier: "a 12 kHz bandwidth" (§2.4), modelled; with the coils'
    # inductance it could be far less: a decade lower.
    - {name: amplifier_1p2khz, set: {bearing.amplifier.bandwidth_hz: 1200}}
    # The probe: linear except "towards the end of the range" (§2.6), which
    # the thesis bounds at 254 um: rolling off from there.
    - {name: probe_rolloff_from_254um, set: {bearing.probe.rolloff_start_m: 254e-6}}
    # The uncertainties the thesis does state (§5.4, §5.5): the actuator
    # constants (2.6e-6, 2.79e-6 N m^2/A^2) and the mass (1.15 kg), +-10 %.
    - name: actuator_constants_minus_10pct
      set: {bearing.actuator1_constant_n_m2_per_a2: 2.34e-6, bearing.actuator2_constant_n_m2_per_a2: 2.511e-6}
    - name: actuator_constants_plus_10pct
      set: {bearing.actuator1_constant_n_m2_per_a2: 2.86e-6, bearing.actuator2_constant_n_m2_per_a2: 3.069e-6}
    - {name: mass_minus_10pct, set: {bearing.mass_kg: 1.035}}
    - {name: mass_plus_10pct, set: {bearing.mass_kg: 1.265}}
