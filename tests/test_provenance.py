import subprocess

from devrl.runs import provenance


def test_stable_hash_ignores_key_order():
    assert provenance.stable_hash({"a": 1, "b": [1, 2]}) == \
        provenance.stable_hash({"b": [1, 2], "a": 1})
    assert provenance.stable_hash({"a": 1}) != provenance.stable_hash({"a": 2})


def test_git_state_reads_this_repository():
    state = provenance.git_state()
    assert len(state["commit"]) == 40 and isinstance(state["dirty"], bool)
    assert provenance.commit_exists(state["commit"])
    assert not provenance.commit_exists("0" * 40)


def test_a_new_code_file_makes_the_tree_dirty_and_a_new_notebook_does_not(tmp_path, monkeypatch):
    repo = tmp_path / "repo"
    (repo / "devrl").mkdir(parents=True)
    (repo / "notebooks").mkdir()
    (repo / "devrl" / "a.py").write_text("x = 1\n")
    for args in (["init", "-q"], ["add", "."], ["-c", "user.email=t@t", "-c", "user.name=t",
                                                 "commit", "-qm", "init"]):
        subprocess.run(["git", *args], cwd=repo, check=True)
    monkeypatch.setattr(provenance, "REPO_ROOT", repo)
    assert provenance.git_state()["dirty"] is False
    (repo / "notebooks" / "n.ipynb").write_text("{}")
    assert provenance.uncommitted_code() == []
    (repo / "devrl" / "b.py").write_text("y = 2\n")
    assert provenance.uncommitted_code() == ["devrl/b.py"]
    assert provenance.git_state()["dirty"] is True


def test_the_code_a_process_runs_is_the_tree_when_it_started(tmp_path, monkeypatch):
    """An edit made while a process computes changes neither what it runs nor
    its records: the state is taken once."""
    repo = tmp_path / "repo"
    (repo / "devrl").mkdir(parents=True)
    (repo / "devrl" / "a.py").write_text("x = 1\n")
    for args in (["init", "-q"], ["add", "."], ["-c", "user.email=t@t", "-c", "user.name=t",
                                                 "commit", "-qm", "init"]):
        subprocess.run(["git", *args], cwd=repo, check=True)
    monkeypatch.setattr(provenance, "REPO_ROOT", repo)
    provenance.code_at_start.cache_clear()
    try:
        start = provenance.code_at_start()
        (repo / "devrl" / "a.py").write_text("x = 2\n")
        assert provenance.git_state()["dirty"] is True
        assert provenance.code_at_start() == start and start["dirty"] is False
        assert start["changed"] == []
    finally:
        provenance.code_at_start.cache_clear()


def test_the_cpu_model_is_read_from_cpuinfo(tmp_path):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text("processor\t: 0\nvendor_id\t: AuthenticAMD\nmodel name\t: AMD EPYC 7B13\n"
                       "processor\t: 1\nmodel name\t: AMD EPYC 7B13\n")
    assert provenance.cpu_model(cpuinfo) == "AMD EPYC 7B13"
    assert provenance.cpu_model(tmp_path / "absent") == (provenance.platform.processor() or None)
