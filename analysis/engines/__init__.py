"""Engine adapters: everything that differs between LAMMPS and LIGGGHTS outside the
input templates (data-file layout, dump column names, log parsing). After the store
step nothing knows which engine ran."""
