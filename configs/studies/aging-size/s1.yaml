# Aging and size study (docs/studies/aging-size/), arm S1: does an N = 1000 pack at
# mu = 0 settle, or age towards a reversible (quiet) state? Three seeds the other
# scenes do not use, 3000 cycles, every cycle kept after a 10-cycle transient, the
# contact window over the last 100 cycles (its twin s1-early.yaml has the first 100).
scene: aging-s1
sweep:
  mu: [0]
  seeds: [11, 12, 13]
  cycles: 3000
model:
  n_mobile: 1000
protocol:
  wall_drive: move        # the drive its committed results were made with (docs/model-choices.md)
  strain_rate: 0.5        # the default scene's drive: T = 0.4 s
  timestep: 8.0e-5        # 5000 steps a cycle
  compaction_time: 0.6
  settle_time: 0.1
sampling:
  transient_cycles: 10
  window_cycles: 100
  window_at: end
  samples_per_cycle: 100
  keep_contact_samples: false   # the constraints reduce while the samples stream
execution:
  chunk_cycles: 100
