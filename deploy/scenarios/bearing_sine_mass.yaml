# Thesis Figs. 3-12, 4-7, 5-8, 5-14, 5-16: a 40 Hz, 50 um sine with 0, 100 and
# 400 g added to the target, for every bearing controller.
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
