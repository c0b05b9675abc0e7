"""The environment instances of Chapter 4 (thesis §4.3.3, Figure 4.1).

An 11×11 grid holds six objects; object O_i is the ordered list of cells
L_i = (p_i^1, ..., p_i^{l_i}) an actor must ACT on, in order, to take it from
state 0 to state l_i (§4.3.1). Cells are (x, y) with UP increasing y. The lists
are the original code's (``Playroom2`` for E6, ``Playroom4`` for Eh), since the
thesis gives none; where they contradict the thesis' description (shared
cells in E6, a non-nested O6 in Eh) the chapter's deviations table says so.
"""

from __future__ import annotations

from dataclasses import dataclass

from devrl.runs.validation import check_choice

GRID_SIZE = 11
START = (5, 5)

Cell = tuple[int, int]


@dataclass(frozen=True)
class Layout:
    """One environment instance: its objects and which ones the learner controls.

    Bob can advance every object; the learner only those marked controllable
    (E1 and E3 model objects the learner cannot reproduce, §4.3.3).
    """

    name: str
    objects: tuple[tuple[Cell, ...], ...]
    controllable: tuple[bool, ...]

    def __post_init__(self):
        if len(self.objects) != len(self.controllable):
            raise ValueError(f"{self.name}: {len(self.objects)} objects but "
                             f"{len(self.controllable)} controllability flags")
        for cells in self.objects:
            for x, y in cells:
                if not (0 <= x < GRID_SIZE and 0 <= y < GRID_SIZE):
                    raise ValueError(f"{self.name}: cell {(x, y)} is off the grid")

    @property
    def lengths(self) -> tuple[int, ...]:
        """l_i, the number of cells (and final state) of each object."""
        return tuple(len(cells) for cells in self.objects)


def shortest_path_length(cells, start: Cell = START) -> int:
    """Steps of an optimal actor without sticky actions through ``cells``, from ``start``.

    The actor walks to each cell in order (Manhattan distance, the grid has no walls) and
    ACTs once on it."""
    steps, here = 0, start
    for cell in cells:
        steps += abs(cell[0] - here[0]) + abs(cell[1] - here[1]) + 1
        here = cell
    return steps


_E6_OBJECTS = (
    ((8, 8), (2, 8)),
    ((2, 2), (8, 2)),
    ((3, 3), (6, 8)),
    ((8, 2), (8, 8)),
    ((2, 8), (4, 4)),
    ((7, 7), (4, 2)),
)

_EH_BASE = ((8, 8), (2, 8), (2, 2), (5, 7), (3, 9), (2, 6))
_EH_OBJECTS = tuple(_EH_BASE[:k] for k in range(2, 7)) + (
    ((8, 8), (2, 8), (2, 2), (5, 7), (6, 10), (2, 6), (5, 5)),
)
_EH_NESTED_OBJECTS = _EH_OBJECTS[:5] + (_EH_BASE + ((5, 5),),)

LAYOUTS: dict[str, Layout] = {
    "E6": Layout("E6", _E6_OBJECTS, (True,) * 6),
    "E3": Layout("E3", _E6_OBJECTS, (True,) * 3 + (False,) * 3),
    "E1": Layout("E1", _E6_OBJECTS, (True,) + (False,) * 5),
    "Eh": Layout("Eh", _EH_OBJECTS, (True,) * 6),
    "Eh-nested": Layout("Eh-nested", _EH_NESTED_OBJECTS, (True,) * 6),
}


def get_layout(name: str) -> Layout:
    """The environment instance called ``name``."""
    return LAYOUTS[check_choice("environment", name, LAYOUTS)]
