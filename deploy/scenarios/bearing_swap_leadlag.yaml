# Live swap between two lead-lags, (3.12) -> (3.13), in the middle of the 40 Hz
# sine, bumpless and not: where the bumpless initialisation of a law with
# integrating state matters (bearing_swap.yaml is lead-lag -> sliding).
#   ./hilnet run deploy/scenarios/bearing_swap_leadlag.yaml --out runs/swap_ll
study: swap
scenario: bearing_swap_leadlag
description: "lead-lag (3.12) -> lead-lag (3.13) in the middle of the 40 Hz sine, bumpless and not"
base: bearing_swap_leadlag_run.yaml
window_s: 0.05
