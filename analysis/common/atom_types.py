"""The atom types every engine template, every dump and the store agree on
(templates/*/ refer to them by number): the two mobile species and the three walls."""

SMALL, BIG, BOTTOM, TOP, SIDE = 1, 2, 3, 4, 5
WALL_TYPES = (BOTTOM, TOP, SIDE)
