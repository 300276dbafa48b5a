"""The scene's data file: LAMMPS's ``atom_style sphere`` data format, which both engines
read (LIGGGHTS is a LAMMPS fork). The simulate stage writes it from a scene; the store
and the constraints read the atom count and types back from it.
"""

import itertools

import numpy as np

from analysis.common.atom_types import ATOM_TYPE_NAMES


def write_data(scene, path) -> None:
    """Write ``scene`` (an ``analysis.simulate.scene.Scene``) as a LAMMPS ``atom_style
    sphere`` data file.

    The density column is a placeholder (1.0): LAMMPS would turn it into a *sphere*
    mass; the template sets disk masses with ``set ... density/disc`` instead. A
    spinning scene gets a Velocities section (vx vy vz wx wy wz): the spins are then
    fixed by the seed alone, where an atom-style ``normal()`` in the input would draw
    from one stream per MPI rank and change with the rank count.
    """
    ids = np.arange(1, scene.n_atoms + 1)
    rows = np.column_stack([ids, scene.type, 2 * scene.radius, np.ones(scene.n_atoms),
                            scene.x, scene.y, np.zeros(scene.n_atoms)])
    header = (
        "LAMMPS data file: frictional disk shear cell\n\n"
        f"{scene.n_atoms} atoms\n{len(ATOM_TYPE_NAMES)} atom types\n\n"
        f"{scene.xlo:.10f} {scene.xhi:.10f} xlo xhi\n"
        f"{scene.ylo:.10f} {scene.yhi:.10f} ylo yhi\n"
        "-0.5 0.5 zlo zhi\n\nAtoms # sphere\n"
    )
    with open(path, "w") as fh:
        fh.write(header + "\n")
        np.savetxt(fh, rows, fmt=["%d", "%d", "%.12g", "%.1f", "%.12g", "%.12g", "%.1f"])
        if scene.omega is not None:
            zero = np.zeros(scene.n_atoms)
            fh.write("\nVelocities\n\n")
            np.savetxt(fh, np.column_stack([ids, zero, zero, zero, zero, zero, scene.omega]),
                       fmt=["%d"] + ["%.1f"] * 5 + ["%.17g"])


def atom_count(data_file) -> int:
    """Number of atoms declared in a LAMMPS data file's header."""
    with open(data_file) as fh:
        for line in fh:
            if line.strip().endswith(" atoms"):
                return int(line.split()[0])
    raise ValueError(f"{data_file}: no '<N> atoms' line in the header")


def atom_types(data_file) -> np.ndarray:
    """Atom types in id order, from a data file written by ``write_data``."""
    with open(data_file) as fh:
        for line in fh:
            if line.startswith("Atoms"):
                break
        # The section's rows: from its first non-blank line to the next blank one.
        section = itertools.takewhile(str.strip, itertools.dropwhile(lambda s: not s.strip(), fh))
        rows = np.loadtxt(section, usecols=(0, 1), dtype=np.int64, ndmin=2)
    types = np.empty(rows.shape[0], dtype=np.int64)
    types[rows[:, 0] - 1] = rows[:, 1]
    return types
