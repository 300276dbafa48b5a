# Issue 13 item 4: the C-bar^i PDF at mu = 0 (studies/cbar_pdf_mu0.py).
# The paper's drive rate 0.1 s^-1 (5x slower, I = 3.6e-4), 25000 steps a cycle.
scene: pdf-slow
sweep:
  mu: [0]
  seeds: [1]
  cycles: 60
model:
  n_mobile: 1000
protocol:
  strain_rate: 0.1
  timestep: 8.0e-5
  compaction_time: 0.6
  settle_time: 0.1
sampling:
  transient_cycles: 40
  window_cycles: 20
  samples_per_cycle: 100
  keep_dumps: true
execution:
  chunk_cycles: 60
