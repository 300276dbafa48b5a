# Overlay on configs/tiny.yaml: the whole run in one chunk (chunk_cycles 10), three seeds.
scene: tiny-unsplit3
sweep:
  mu: [0, 0.1, 1.0]
  seeds: [1, 2, 3]
  cycles: 10
execution:
  chunk_cycles: 10
