# Aging and size study, arm S4: mu = 0.05, inside the paper's glass zone, N = 1000,
# three seeds, 1500 cycles: does a creeping seed cage once aged?
scene: aging-s4
sweep:
  mu: [0.05]
  seeds: [11, 12, 13]
  cycles: 1500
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
  keep_contact_samples: false
execution:
  chunk_cycles: 100
