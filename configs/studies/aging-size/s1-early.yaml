# Arm S1's twin (docs/studies/aging-size/): the same seeds, drive and chunks for the
# first 110 cycles, so the same packs, with the contact window over cycles 10-110:
# eta and C-bar^i of the young pack, to set beside S1's last 100 cycles.
scene: aging-s1-early
sweep:
  mu: [0]
  seeds: [11, 12, 13]
  cycles: 110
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
  window_at: start
  samples_per_cycle: 100
  keep_contact_samples: false
execution:
  chunk_cycles: 100
