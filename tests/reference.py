"""The simple reference implementations the fast paths are checked against.

Everything here is written to be obviously correct, not fast: explicit sets,
grow-and-dedupe, labelled robots. Tests and ``bench/`` import it.
"""

from verifier.grid import DIRECTIONS, neighbour, pack, unpack


def naive_animals(n):
    """Grow every (n-1)-animal by one neighbour and dedupe up to translation."""
    level = {pack([(0, 0)])}
    for _ in range(n - 1):
        grown = set()
        for mask in level:
            cells = set(unpack(mask))
            for cell in cells:
                for d in DIRECTIONS:
                    nb = neighbour(cell, d)
                    if nb not in cells:
                        grown.add(pack(cells | {nb}))
        level = grown
    return level
