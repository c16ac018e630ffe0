# A plant of one's own (voice_coil.cc, built as a plugin) under a controller
# of one's own (voice_coil_pid.py): a 100 um step of the voice-coil stage,
# real time over Fast DDS at 1 kHz. Lockstep: --set mode=lockstep.
#   ./hilnet install --prefix P
#   cmake -S examples/custom_plant -B examples/custom_plant/build -DCMAKE_PREFIX_PATH=P
#   cmake --build examples/custom_plant/build
#   ./hilnet run examples/custom_plant/voice_coil_step.yaml --out runs/voice_coil
scenario: voice_coil_step
description: "100 um step of a voice-coil stage from a plant plugin, a Python PID, real time over DDS"
plant:
  type: plugin
  library: build/libvoice_coil.so   # beside this scenario
  params:                           # read by the plugin's constructor
    mass_kg: 0.25
    flexure_stiffness_n_per_m: 400
    force_constant_n_per_a: 8.0
    encoder_resolution_m: 0.1e-6
mode: realtime
# transport: fastdds by default; cyclonedds when security: on (docs/security.md)
duration_s: 1.0
sample_rate_hz: 1000
controller: voice_coil_pid.yaml     # beside this scenario
reference:
  type: step
  initial_m: 0.0
  final_m: 100.0e-6
  step_time_s: 0.2
watchdog:
  timeout_s: 0.05
  startup_grace_s: 0.5
