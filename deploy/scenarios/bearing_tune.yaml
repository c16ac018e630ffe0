# Live tuning of (3.12)'s gain, 25 -> 30, in the middle of the 40 Hz sine:
# the run with gain 25 throughout, with 30 throughout, and tuned at 0.5 s.
# The tuned run must move from the first trajectory to the second and stray
# no further (excursion_beyond_both_m), with the new gain in effect at its
# sample (samples_late).
#   ./hilnet run deploy/scenarios/bearing_tune.yaml --out runs/tune
study: swap
scenario: bearing_tune
description: "(3.12) gain 25 -> 30 in the middle of the 40 Hz sine"
base: bearing_tune_run.yaml
window_s: 0.05
