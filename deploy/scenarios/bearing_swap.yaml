# Live swap, lead-lag (3.12) -> sliding (5.27), in the middle of the 40 Hz sine:
# the run without the swap, the swap with bumpless initialisation (the shadow
# tracks the applied currents; its first commands blend in over 5 ms), and the
# swap without it. swap_transient_m is the largest deviation of the target from
# the no-swap run over the 50 ms after the swap.
#   ./hilnet run deploy/scenarios/bearing_swap.yaml --out runs/swap
#   ./hilnet run deploy/scenarios/bearing_swap.yaml --out runs/swap_rt --set mode=realtime
study: swap
scenario: bearing_swap
description: "lead-lag -> sliding in the middle of the 40 Hz sine, bumpless and not"
base: bearing_swap_run.yaml
window_s: 0.05
