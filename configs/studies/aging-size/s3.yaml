# Aging and size study, arm S3: S1's seed 11 at the paper's drive (0.1 s^-1, mean
# rate: T = 2 s), 400 cycles: is it inside S1's seed scatter at equal age? The
# timestep stays S1's (8e-5 s, t_c / 6: 25,000 steps a cycle) so that the drive rate
# is the only difference; the paper's 4e-5 s would double the cost and change two
# things at once.
scene: aging-s3
sweep:
  mu: [0]
  seeds: [11]
  cycles: 400
model:
  n_mobile: 1000
protocol:
  wall_drive: move        # the drive its committed results were made with (docs/model-choices.md)
  strain_rate: 0.1
  timestep: 8.0e-5
  compaction_time: 0.6
  settle_time: 0.1
sampling:
  transient_cycles: 10
  window_cycles: 100
  window_at: end
  samples_per_cycle: 100
  keep_contact_samples: false
execution:
  chunk_cycles: 20
