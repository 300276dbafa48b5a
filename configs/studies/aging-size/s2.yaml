# Aging and size study, arm S2: mu = 0 at N = 4000 (twice the width and height of
# S1's pack), two seeds, 800 cycles: set beside S1 at equal age. Compaction given more
# time for the taller pack (the preparation refuses a pack still moving).
scene: aging-s2
sweep:
  mu: [0]
  seeds: [11, 12]
  cycles: 800
model:
  n_mobile: 4000
protocol:
  wall_drive: move        # the drive its committed results were made with (docs/model-choices.md)
  strain_rate: 0.5
  timestep: 8.0e-5
  compaction_time: 1.0
  settle_time: 0.2
sampling:
  transient_cycles: 10
  window_cycles: 100
  window_at: end
  samples_per_cycle: 100
  keep_contact_samples: false
execution:
  chunk_cycles: 100
