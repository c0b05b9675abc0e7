import numpy as np
import pytest

from devrl.clic.claims import layout_facts
from devrl.clic.layouts import LAYOUTS, Layout, get_layout, shortest_path_length
from devrl.runs.validation import ParameterError


def test_e6_shortest_paths_are_14():
    assert [shortest_path_length(c) for c in LAYOUTS["E6"].objects] == [14] * 6


def test_eh_shortest_paths():
    assert [shortest_path_length(c) for c in LAYOUTS["Eh"].objects] == [14, 21, 30, 35, 40, 49]


def test_eh_lists_extend_one_cell_at_a_time_except_code_o6():
    objects = LAYOUTS["Eh"].objects
    for shorter, longer in zip(objects[:4], objects[1:5]):
        assert longer[:-1] == shorter
    assert objects[5] == ((8, 8), (2, 8), (2, 2), (5, 7), (6, 10), (2, 6), (5, 5))
    nested = LAYOUTS["Eh-nested"].objects
    assert nested[5] == objects[4] + ((5, 5),)


def test_e1_e3_share_e6_objects_with_fewer_controllable():
    assert LAYOUTS["E1"].objects == LAYOUTS["E3"].objects == LAYOUTS["E6"].objects
    assert LAYOUTS["E1"].controllable == (True, False, False, False, False, False)
    assert sum(LAYOUTS["E3"].controllable) == 3 and all(LAYOUTS["E6"].controllable)


def test_layout_validation():
    with pytest.raises(ValueError, match="off the grid"):
        Layout("bad", (((11, 0),),), (True,))
    with pytest.raises(ParameterError, match="environment='E7'"):
        get_layout("E7")


def test_layout_facts_report_the_code_lists_discrepancies():
    facts = {f["measured on the lists used"]: f for f in layout_facts()}
    shared = facts["cells shared by two E6 objects"]
    assert (shared["value"], shared["as the thesis says"]) == ("3", "no")
    assert facts["max l_i − min l_i in E6"]["as the thesis says"] == "yes"
    assert facts["pairs (L_i, L_i+1) with L_i ⊄ L_i+1"]["value"] == "1"
    # paths 14, 21, 30, 35, 40, 49 against E6's 14: O1 the same (not easier), O2 and O3
    # harder (not easier, not the same); O4-O6 harder, as stated
    assert facts["Eh objects whose shortest path compares to E6's (14) as stated"]["value"] == "3 of 6"


def test_imitation_running_sum():
    from devrl.clic.figures import imitation_per_period

    values = np.array([[100.0, 0, 0, 100, 0, 0, 0]])
    np.testing.assert_array_equal(imitation_per_period(values, logs=3),
                                  [[100, 100, 100, 100, 100, 100, 0]])
