# The config's schema: every key's type, bounds, default, units (x-units) and meaning
# (description). docs/config.md is generated from it: python -m shear_workflow.config_doc
$schema: https://json-schema.org/draft/2020-12/schema
description: >-
  A scene (the model's numbers, the protocol, the sampling) and a sweep over friction coefficients,
  seeds and cycle counts. Units are cgs. Defaults are the paper's parameters wherever the
  paper gives one.
type: object
additionalProperties: false
required: [scene, sweep]
properties:
  scene:
    type: string
    pattern: ^[A-Za-z0-9_.-]+$
    description: >-
      name; results go to `results/{scene}/`: 1 to 64 letters, digits, `_`, `.`, `-`, starting
      with a letter or digit (so never `.`, `..` or a hidden folder). A scene's folder that
      is a link to another folder under `results/` is refused (`results/` itself may be a
      link)
  engine:
    enum: [lammps, liggghts]
    default: lammps
    description: >-
      engine running the scene: `lammps` or `liggghts` (see [LAMMPS and LIGGGHTS](engines.md))
  sweep:
    description: >-
      Either a grid (mu x seeds, every run `cycles` long) or an explicit table `runs: {mu:
      [cycles of each independent run, ...]}` whose runs get seeds first_seed, first_seed
      + 1, ... in table order.
    type: object
    additionalProperties: false
    properties:
      mu:
        type: array
        minItems: 1
        items: {$ref: '#/$defs/mu'}
        description: >-
          list of friction coefficients (>= 0). A quoted string keeps its spelling in paths
          (`"1e-8"`); a number is written in Python's shortest form
        x-units: '1'
      seeds:
        type: array
        minItems: 1
        items:
          type: integer
          minimum: 1
          maximum: 2147483647
          description: >-
            at most 2^31 - 1: what every file holds exactly (netCDF-3's int32 attributes)
        default: [1]
        description: >-
          seeds of the independent runs of each mu (the same seed gives the same initial packing
          at every mu), 1 to 2^31 - 1: the largest every file holds exactly
      cycles:
        type: integer
        minimum: 1
        description: cycles of every run of the grid
        x-units: cycle
      runs:
        type: object
        minProperties: 1
        propertyNames: {$ref: '#/$defs/mu_text'}
        additionalProperties:
          type: array
          minItems: 1
          items: {type: integer, minimum: 1}
        description: >-
          instead of mu/seeds/cycles, a table `{mu: [cycles of each run, ...]}`; runs get
          seeds `first_seed`, `first_seed + 1`, ... in table order, each its own packing
        x-units: cycle
      first_seed:
        type: integer
        minimum: 1
        maximum: 2147483647
        default: 1
        description: >-
          first seed of a `runs` table (its last run's seed at most 2^31 - 1)
    oneOf:
    - required: [mu, cycles]
      not:
        required: [runs]
    - required: [runs]
      not:
        anyOf:
        - required: [mu]
        - required: [cycles]
        - required: [seeds]
  model:
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_mobile:
        type: integer
        minimum: 20
        maximum: 10000000
        default: 10000
        description: >-
          mobile disks, at least 20 (fewer leave the top wall one or two disks and the pack
          no bulk); the box is the paper's 120 cm scaled by sqrt(N / 10^4)
      d_small:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: diameter of the small disks
        x-units: cm
      d_big:
        type: number
        exclusiveMinimum: 0
        default: 1.4
        description: diameter of the big disks
        x-units: cm
      small_fraction:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.6666666666666666
        description: number fraction of small disks
        x-units: '1'
        x-doc-default: 2/3
      density:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: areal density (disk mass rho pi r^2, inertia m r^2 / 2)
        x-units: g cm^-2
      kn:
        type: number
        exclusiveMinimum: 0
        default: 2.0e+8
        description: normal stiffness; kt = 2/7 kn
        x-units: g cm^-1 s^-2
      gamma_n:
        type: number
        minimum: 0
        default: 11900
        description: normal damping; gamma_t = gamma_n / 2
        x-units: cm^-1 s^-1
  protocol:
    type: object
    additionalProperties: false
    default: {}
    properties:
      pressure:
        type: number
        exclusiveMinimum: 0
        default: 98100
        description: top-wall pressure (force per length)
        x-units: g s^-2
      strain_amplitude:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 0.5
        default: 0.05
        description: gamma0, in (0, 0.5)
        x-units: '1'
      strain_rate:
        type: number
        exclusiveMinimum: 0
        default: 0.1
        description: >-
          the drive's strain rate: its mean absolute value, the period T = 4 gamma0 / rate
          (2 s at the paper's numbers), or with `rate_is: peak` its peak, T = 2 pi gamma0
          / rate (pi s)
        x-units: s^-1
      rate_is:
        type: string
        enum: [mean, peak]
        default: mean
        description: >-
          how `strain_rate` is read: `mean` or `peak` ([model-choices.md](model-choices.md),
          "The drive period")
      timestep:
        type: number
        exclusiveMinimum: 0
        default: 4.0e-5
        description: >-
          refused above t_c / 4, warned about above t_c / 6, where the speed-against-error
          study saw the first shifts (t_c: Hertz contact time at the configured pressure,
          stiffness and masses, printed with the message)
        x-units: s
      compaction_time:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: compaction under P
        x-units: s
      settle_time:
        type: number
        exclusiveMinimum: 0
        default: 0.2
        description: time at the run's mu before the shear starts
        x-units: s
      compaction_mu:
        type: number
        minimum: 0
        default: 0.0
        description: >-
          friction while compacting (high mu jams the pack against the walls)
        x-units: '1'
      spin:
        type: number
        minimum: 0
        description: >-
          rms angular velocity (Gaussian, seed-determined) the disks are created with; the
          frictionless compaction keeps it, so at mu = 0 (no torque) the disks rotate ballistically
          (RMSD slope 2, as in the paper); 0 leaves them at rest
        x-units: rad s^-1
        x-doc-default: half the strain rate
      wall_drive:
        enum: [oscillator, move]
        default: oscillator
        description: >-
          how the engine moves the bottom and side walls along the drive: `oscillator`,
          each wall disk an undamped spring oscillator whose discrete orbit is the drive
          (no formula evaluated per step), or `move`, `fix move` with formulas of t, the
          drive of runs made before December 2026: set it to extend or re-analyse those
          ([model-choices.md](model-choices.md), "The walls' drive")
      allow_unstable_timestep:
        type: boolean
        default: false
        description: run although the timestep guard refuses (stability studies)
  sampling:
    type: object
    additionalProperties: false
    default: {}
    properties:
      transient_cycles:
        type: integer
        minimum: 1
        default: 1000
        description: aging cycles discarded before the kept frames (>= 1)
        x-units: cycle
      window_cycles:
        type: integer
        minimum: 1
        default: 700
        description: >-
          cycles of the measurement window (contact samples, quarter-cycle frames); the eta
          probabilities, C-bar and the force PDFs average over all of them
        x-units: cycle
      window_at:
        description: >-
          where the window lies: `end`, the last `window_cycles` of `sweep.cycles` (the steady
          part of the run; a self-extending run's window stays at the end of its shortest
          length, and raising `sweep.cycles` re-runs only the chunks of the moved window),
          `start`, right after the transient, or the window's first cycle (an integer)
        default: end
        oneOf:
        - type: string
          enum: [start, end]
        - {type: integer, minimum: 0}
        x-units: cycle
      samples_per_cycle:
        type: integer
        minimum: 4
        multipleOf: 4
        default: 100
        description: >-
          contact samples a cycle, a multiple of 4 (maximal strain is a sample) dividing the
          steps of a cycle
        x-units: cycle^-1
      keep_contact_samples:
        type: boolean
        default: true
        description: >-
          write `contacts.nc`; false reduces the samples while streaming and keeps only `constraints.nc`
      keep_dumps:
        type: boolean
        default: false
        description: >-
          keep the raw contact-sample files (`engine/shear*.samples.contacts`) after conversion
      cycle_forces:
        type: string
        enum: [all, window]
        default: all
        description: >-
          the frames of `cycle_contacts.nc` that keep `fn` and `ft`: `all`, or `window`, the
          measurement window's `window_cycles + 1` frames (NaN at the others; attributes `force_first_frame`,
          `force_frames`). Only the maps read them, at the window's first frame; the forces
          are 0.98 of the file's bytes (i, j and frame compress to 0.4 bytes a record)
      traj_format:
        type: string
        enum: [amber, compressed]
        default: amber
        description: >-
          `traj.nc` and `traj_quarter.nc`: `amber`, the AMBER convention's netCDF-3 layout,
          which MDAnalysis, OVITO and VMD open (its lengths and time in the convention's angstrom
          and picosecond through scale factors over the stored cm and cycles: docs/outputs.md);
          `compressed`, netCDF-4 with byte shuffle and zlib, lossless, the same variables
          and values (xarray and the netCDF library read it alike; a reader limited to netCDF-3
          does not). Like the other storage keys it re-stores no finished run: runs stored
          after the change (new, extended, or `--forcerun store_traj`) take it
      traj_bits:
        type: integer
        minimum: 1
        maximum: 52
        description: >-
          with `traj_format: compressed`, the mantissa bits the coordinates keep (netCDF BitRound;
          52 is lossless, 23 is float32's precision); lossy, measured in [cost.md](cost.md).
          The rotation stays exact
        x-units: bit
        x-doc-default: '(unset: every bit)'
      traj_period:
        type: integer
        minimum: 1
        default: 1
        description: >-
          a power of 2 P, with `traj_format: compressed`: traj.nc keeps only the frames of
          the multiples of P, the measurement window's and the last (0.47 % of a 9e5-cycle
          run's at P = 256), and stores beside them what the analysis needs of every other
          cycle, computed by the store as it reads every frame: each cycle's phi, one-cycle
          TMSD and Voronoi neighbour-set changes, and the sums over the pairs of frames of
          the lags of stride below P and of the run's last 2m lags. Lossless: the dynamics
          analysis gives what it gives from every frame ([long-runs.md](long-runs.md), "Frames
          on a period grid"). The store then fixes `analysis.overlap_a` for the run, and a
          stored run's period or overlap_a cannot change without its engine run again
        x-units: cycle
      keep_cycle_dumps:
        type: boolean
        default: true
        description: >-
          keep each chunk's per-cycle dumps (`engine/chunk*.strobe.dump.gz`, `engine/chunk*.cycle.contacts`)
          after `traj.nc` and `cycle_contacts.nc` hold them. false keeps one copy: the store
          files, hard-linked into `engine/` with a ledger of what they hold, which a run extended
          later appends to, and the last two restarts; only a store that changes the files'
          layout then needs the engine run again ([long-runs.md](long-runs.md#one-copy-of-the-per-cycle-data))
  execution:
    type: object
    additionalProperties: false
    default: {}
    properties:
      chunk_cycles:
        type: integer
        minimum: 1
        default: 100
        description: >-
          cycles per restartable chunk: the most a killed engine job loses
        x-units: cycle
      ranks:
        type: integer
        minimum: 1
        default: 1
        description: >-
          MPI ranks per engine job (used when Snakemake gives the job that many cores)
      max_hours:
        type: number
        exclusiveMinimum: 0
        default: 8
        description: >-
          the budget: every plan prints what is left of the scene will cost (CPU-hours, wall
          time on the cores given, memory, disk); a run estimated above this many hours of
          wall time is refused before any job until it is raised (a dry run only says so).
          `configs/paper.yaml` sets 10^6
        x-units: hour
      time_limit_minutes:
        type: integer
        minimum: 10
        default: 1440
        description: >-
          the scheduler's wall-time limit per job: an engine job runs as many chunks as fit
          it; a chunk asking for more stops the workflow before any job runs
        x-units: minute
  extension:
    description: >-
      Runs that extend themselves: with max_cycles set, a run goes on past its `cycles`, a
      chunk at a time, until the criteria in `until` hold or it reaches max_cycles. `cycles`
      is then the shortest a run may be.
    type: object
    additionalProperties: false
    default: {}
    properties:
      max_cycles:
        type: integer
        minimum: 0
        default: 0
        description: >-
          0: every run is exactly its `cycles` long. Otherwise the longest a run may grow:
          it goes on past its `cycles`, a chunk at a time, until the criteria of `extension.until`
          hold at a chunk boundary, or it reaches `max_cycles` ([long-runs.md](long-runs.md#self-extending-runs))
        x-units: cycle
      until:
        type: array
        uniqueItems: true
        items:
          # steady, then every relaxation time of analysis.dynamics.observables: filled in
          # by shear_workflow.configuration when it loads this schema
          enum: [steady]
          x-and-relaxation-times: true
        default: [steady, tau_tmsd, tau_cont]
        description: >-
          what a self-extending run goes on for: `steady` (the aging test passes), or a
          relaxation time (`tau_cont`, `tau_tmsd`, ...: that time is measured, not censored)
  analysis:
    type: object
    additionalProperties: false
    default: {}
    properties:
      overlap_a:
        type: number
        exclusiveMinimum: 0
        default: 0.3
        description: self-overlap threshold a
        x-units: d_s
      d2min_cutoff:
        type: number
        exclusiveMinimum: 0
        default: 2.0
        description: D2min neighbour cutoff (centre to centre, reference frame)
        x-units: d_s
      eps:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 1.0e-6
        description: Coulomb-edge tolerance of the contact states
        x-units: '1'
      lag_grid:
        type: string
        enum: [auto, all, banded]
        default: auto
        description: >-
          the dynamics analysis's lags: `all` (every lag, averaged over every origin, with
          the run in memory), `banded` (one pass over the frames in bounded memory: every
          lag below 32 cycles with every origin, then 16 lags an octave averaged over the
          origins that are multiples of the lag's step, docs/long-runs.md), `auto` (`all`
          when it fits `analysis.memory_gb`)
      memory_gb:
        type: number
        exclusiveMinimum: 0
        default: 4
        description: >-
          memory the dynamics analysis may take; with `lag_grid: auto` a run whose analysis
          on every lag would need more (about 450 bytes an atom a frame, plus 8 T^2 bytes)
          goes on the banded grid
        x-units: GB
      slope_decades:
        type: number
        exclusiveMinimum: 0
        default: 1
        description: >-
          the long-time TMSD and RMSD slopes are fitted over the last this many decades of
          each run's lags, [t_max / 10^k, t_max]; `summary.csv` records each fit's lags (`tmsd_slope_lag_min`,
          `_lag_max`). The paper fits the last three decades of its 6e4-cycle curves; a run
          of a few hundred cycles has one decade past the cage
        x-units: decade
      cage_size:
        type: number
        exclusiveMinimum: 0
        default: 0.1
        description: >-
          a mu is in the glass zone when its slope's upper bound is below 0.2 **and** its
          late TMSD (`tmsd_late`) below the square of this (0.01 cm^2)
        x-units: d_s
      age_block:
        type: integer
        minimum: 1
        default: 10
        description: >-
          cycles a block of the aging series averages over (`dynamics.nc` `age_*`, the aging
          figure)
        x-units: cycle
  speed_vs_error:
    description: >-
      the speed-against-error study of this config (see [Speed against error](speed-vs-error.md));
      it changes nothing of the scene's own runs nor their config hash
    type: object
    additionalProperties: false
    required: [reference, knobs]
    properties:
      name:
        type: string
        pattern: ^[A-Za-z0-9_.-]+$
        default: speed-vs-error
        description: results go to `results/{name}/`
      reference:
        description: >-
          the keys the reference changes in this config; `sweep.mu` and `sweep.seeds` (at
          least two: their spread is the noise) are required
        type: object
        additionalProperties: false
        required: [sweep]
        properties:
          sweep:
            type: object
            additionalProperties: false
            required: [mu, seeds]
            properties:
              mu:
                type: array
                minItems: 1
                items: {$ref: '#/$defs/mu'}
              seeds:
                type: array
                minItems: 2
                items: {type: integer, minimum: 1}
                description: 'at least two: the seed-to-seed spread is the noise'
          model: {type: object}
          protocol: {type: object}
          sampling: {type: object}
          execution: {type: object}
          analysis: {type: object}
      knobs:
        description: >-
          values to try, one knob at a time: `timestep`, `strain_rate`, `n_mobile`, `samples_per_cycle`,
          `window_cycles`
        type: object
        additionalProperties: false
        properties:
          timestep:
            type: array
            items: {type: number, exclusiveMinimum: 0}
          strain_rate:
            type: array
            items: {type: number, exclusiveMinimum: 0}
          n_mobile:
            type: array
            items: {type: integer, minimum: 20, maximum: 10000000}
          samples_per_cycle:
            type: array
            items: {type: integer, minimum: 4, multipleOf: 4}
          window_cycles:
            type: array
            items: {type: integer, minimum: 1}
      scenes:
        description: >-
          config files whose combination of the five knobs gets a row `knob = scene`
        type: array
        items: {type: string}
        default: []
    x-doc-default: (none)
$defs:
  mu_text:
    type: string
    pattern: ^(0|[1-9][0-9]*)?(\.[0-9]+)?([eE][-+]?[0-9]+)?$
    minLength: 1
  mu:
    description: >-
      friction coefficient (>= 0); a quoted string keeps its spelling in paths
    anyOf:
    - {type: number, minimum: 0}
    - {$ref: '#/$defs/mu_text'}
