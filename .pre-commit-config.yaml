# `make hooks` installs these: before each commit, the lint and the type check that
# `make test` runs, with the checkout's own pinned tools (no download).
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff
        entry: .venv/bin/python -m ruff check
        language: system
        types: [python]
      - id: mypy
        name: mypy (devrl/)
        entry: .venv/bin/python -m mypy
        language: system
        types: [python]
        pass_filenames: false
