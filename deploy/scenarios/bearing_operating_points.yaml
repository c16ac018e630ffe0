# Thesis Figs. 3-11 and 4-6: 25 um steps starting at a range of gaps, with the
# lead-lag (3.12) and with feedback linearisation (4.9)-(4.10). Each run is the
# base scenario with the start position, the step and the controller set.
#   ./hilnet run deploy/scenarios/bearing_operating_points.yaml --out runs/op
#   ... --set mode=inprocess (fastest) or --set mode=realtime (over DDS)
study: operating_points
scenario: bearing_operating_points
description: "25 um steps from -250 to +225 um, lead-lag (3.12) and feedback linearisation (4.10)"
base: bearing_step_lockstep.yaml
controllers: [leadlag_3_12, feedback_linearization_4_10]
start_m: [-250e-6, -225e-6, -200e-6, -175e-6, -150e-6, -125e-6, -100e-6, -50e-6, 0.0,
          50e-6, 100e-6, 125e-6, 150e-6, 175e-6, 200e-6, 225e-6]
step_m: 25e-6
set:
  duration_s: 1.2
