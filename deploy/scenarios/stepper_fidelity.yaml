# The stepper's exposure figures under the assumptions the thesis leaves open,
# next to its 7.67 nm (classical, ch. 7) and 7.41 nm (LQG, ch. 8):
#   - how its simulation treated friction at zero velocity: exact sticking
#     Coulomb friction (ours), or 10 sgn(q4) evaluated once per fixed step
#     and held over it, as an explicit fixed-step simulation does (its
#     Fig. 8-18 shows the friction "switching at virtually every sampling
#     interval": the sign at the sampling interval), or Simulink's Coulomb
#     and Viscous Friction block;
#   - where its exposure window sits: right at the end of the rise, after a
#     settling allowance (0.1 to 2.0 s here), or the last 500 ms before the
#     next step.
# Every controller runs once under every friction model, with two steps 3.1 s
# apart (a plateau long enough for every window); every window is evaluated on
# the same samples. metrics.cases[] has one row per controller, friction model
# and window; metrics.reproducing_every_thesis_figure the combinations under
# which both thesis figures come out within 10 %.
#   ./hilnet run deploy/scenarios/stepper_fidelity.yaml --out runs/fidelity
study: fidelity
scenario: stepper_fidelity
description: "wafer stepper exposure RMS by friction model and window placement, against the thesis"
base: stepper_lqg_thesis.yaml
controllers: [stepper_classical_7_38, stepper_lqg_ch8, stepper_lqg_y2_integrator]
thesis_rms_m:
  stepper_classical_7_38: 7.67e-9   # §7.7, digital controller
  stepper_lqg_ch8: 7.41e-9          # §8.4
friction_models:
  - name: stick                      # exact Coulomb friction, the stage rests (the shipped plant)
  - name: sign                       # 10 sgn(q4) at the 50 us integration step
    set: {stepper.friction.model: sign}
  - name: sign_per_sample            # 10 sgn(q4) at the 0.5 ms sampling interval (Fig. 8-18)
    set: {stepper.friction.model: sign, stepper.substeps: 1}
  - name: viscous_sign               # and 80 N s/m (10 N more at the moves' 0.12 m/s peak)
    set: {stepper.friction.model: viscous_sign, stepper.friction.viscous_n_s_per_m: 80}
windows:
  # Where the 500 ms window starts after the rise: at its end (the text read
  # literally), after 100 ms of settling (the shipped scenarios), and on in
  # 100 ms steps through the plateau; the last is the 500 ms before the next
  # step (the most likely reading: docs/results.md).
  - {name: end_of_rise, set: {reference.exposure_delay_s: 0}}
  - {name: settled_100ms, set: {reference.exposure_delay_s: 0.1}}
  - {name: settled_200ms, set: {reference.exposure_delay_s: 0.2}}
  - {name: settled_300ms, set: {reference.exposure_delay_s: 0.3}}
  - {name: settled_400ms, set: {reference.exposure_delay_s: 0.4}}
  - {name: settled_500ms, set: {reference.exposure_delay_s: 0.5}}
  - {name: settled_600ms, set: {reference.exposure_delay_s: 0.6}}
  - {name: settled_700ms, set: {reference.exposure_delay_s: 0.7}}
  - {name: settled_800ms, set: {reference.exposure_delay_s: 0.8}}
  - {name: settled_900ms, set: {reference.exposure_delay_s: 0.9}}
  - {name: settled_1000ms, set: {reference.exposure_delay_s: 1.0}}
  - {name: settled_1100ms, set: {reference.exposure_delay_s: 1.1}}
  - {name: settled_1200ms, set: {reference.exposure_delay_s: 1.2}}
  - {name: settled_1300ms, set: {reference.exposure_delay_s: 1.3}}
  - {name: settled_1400ms, set: {reference.exposure_delay_s: 1.4}}
  - {name: settled_1500ms, set: {reference.exposure_delay_s: 1.5}}
  - {name: settled_1600ms, set: {reference.exposure_delay_s: 1.6}}
  - {name: settled_1700ms, set: {reference.exposure_delay_s: 1.7}}
  - {name: settled_1800ms, set: {reference.exposure_delay_s: 1.8}}
  - {name: settled_1900ms, set: {reference.exposure_delay_s: 1.9}}
  - {name: settled_2000ms, set: {reference.exposure_delay_s: 2.0}}
  - {name: before_next_step, set: {reference.exposure_window: before_next_step, reference.exposure_delay_s: null}}
set:
  mode: inprocess                    # lockstep over DDS gives the same samples (test StepperLoop.*)
  reference.step_interval_s: 3.1
  reference.steps: 2
  duration_s: 6.3
