"""The provenance page's machine column, from hand-made records."""

from devrl.book.provenance_page import compute_label, machine_label


def test_a_machine_shows_its_cpu_and_torchs_kernels():
    machine = {"processor": "x86_64", "node": "vm", "cpu": "AMD EPYC 7B13",
               "torch_cpu_capability": "AVX2"}
    assert machine_label(machine) == "x86_64, AMD EPYC 7B13, torch AVX2"
    assert machine_label({**machine, "cpu": None}) == "x86_64, unknown CPU, torch AVX2"


def test_a_record_stored_before_the_cpu_was_recorded_says_so():
    assert machine_label({"processor": "x86_64", "node": "vm"}) == "x86_64 (model not recorded)"


def test_compute_time_is_a_lower_bound_once_a_run_was_resumed():
    fresh = {"wall_time_s": 3600.0, "resumed": False}
    resumed = {"wall_time_s": 1800.0, "resumed": True}
    assert compute_label([fresh, fresh]) == "2.0 h"
    assert compute_label([fresh, resumed, resumed]) == (
        "≥ 2.0 h (2 resumed: their last process only)")


def test_a_chapter_stored_at_another_profile_is_listed_there_too(tmp_path):
    from devrl.book.provenance_page import _listed_profiles
    from devrl.runs.provenance import REPO_ROOT
    from devrl.runs.store import ResultStore

    # the committed store holds Chapter 3's small runs (the scorecard's comparison)
    assert _listed_profiles({3: "paper", 2: "paper"}, ResultStore(REPO_ROOT / "results")) == [
        (2, "paper"), (3, "paper"), (3, "small")]
    assert _listed_profiles({3: "paper"}, ResultStore(tmp_path)) == [(3, "paper")]
