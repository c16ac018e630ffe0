# Live swap to a new instance of the same lead-lag (3.12) in the middle of the
# 40 Hz sine, bumpless and not: the two track the sine alike, so
# swap_transient_m (the largest deviation from the run without the swap over
# the 50 ms after it) is the swap's own transient. bearing_swap.yaml is
# lead-lag -> sliding, whose trajectories differ by 40 um.
#   ./hilnet run deploy/scenarios/bearing_swap_upgrade.yaml --out runs/swap_upgrade
study: swap
scenario: bearing_swap_upgrade
description: "lead-lag (3.12) -> a new (3.12) in the middle of the 40 Hz sine, bumpless and not"
base: bearing_swap_upgrade_run.yaml
window_s: 0.05
