"""Chapter 4's claims, each tested on the regenerated data (thesis §4.3-4.5)."""

from __future__ import annotations

from itertools import combinations

from devrl.claims import Claim
from devrl.clic.layouts import LAYOUTS, shortest_path_length


def _exact(value, **kwargs) -> Claim:
    """A claim about the environment definitions: an exact count, no sampling."""
    return Claim.test(chapter=4, figure="4.1", value=value, ci=(value, value), **kwargs)


def layout_claims(profile: str) -> list[Claim]:
    """§4.3.3's description of E6 and Eh, checked on the object lists used."""
    e6, eh = LAYOUTS["E6"], LAYOUTS["Eh"]
    shared = sum(len(set(a) & set(b)) for a, b in combinations(e6.objects, 2))
    spread = max(e6.lengths) - min(e6.lengths)
    not_nested = sum(not set(a) <= set(b) for a, b in zip(eh.objects, eh.objects[1:]))
    e6_path = shortest_path_length(e6.objects[0])
    expected = ("<", "<", "=", ">", ">", ">")  # thesis: O1, O2 easier, O3 same, O4-O6 harder
    observed = tuple("<" if p < e6_path else "=" if p == e6_path else ">"
                     for p in map(shortest_path_length, eh.objects))
    matches = sum(e == o for e, o in zip(expected, observed))
    return [
        _exact(thesis="E6: objects are independent, L_i ∩ L_j = ∅",
               statistic="cells shared by two E6 objects", value=shared,
               direction="less", threshold=0.5, profile=profile, n=len(e6.objects)),
        _exact(thesis="E6: objects have the same difficulty, l_i = l_j",
               statistic="max l_i − min l_i in E6", value=spread,
               direction="equivalent", threshold=0, margin=0.5, profile=profile,
               n=len(e6.objects)),
        _exact(thesis="Eh: hierarchical objects, L_1 ⊂ L_2 ⊂ … ⊂ L_6",
               statistic="pairs (L_i, L_i+1) with L_i ⊄ L_i+1", value=not_nested,
               direction="less", threshold=0.5, profile=profile, n=len(eh.objects) - 1),
        _exact(thesis="Eh: O1, O2 easier than E6's objects, O3 the same, O4–O6 harder",
               statistic="Eh objects whose shortest path compares to E6's (14) as stated",
               value=matches, direction="equivalent", threshold=len(expected), margin=0.5,
               profile=profile, n=len(expected)),
    ]
