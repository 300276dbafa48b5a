# Overlay on configs/tiny.yaml: the project's chunking (chunk_cycles 5), three seeds.
scene: tiny-split3
sweep:
  mu: [0, 0.1, 1.0]
  seeds: [1, 2, 3]
  cycles: 10
