title: "devrl: Intrinsically Motivated and Interactive RL, regenerated"
author: devrl contributors, after Pierre Fournier (2019)
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [.venv, _build, .pytest_cache, .git, results, tests, benchmarks, claims, figures, "**.ipynb_checkpoints", "**/README.md", README.md]

execute:
  # Notebooks are executed beforehand by `python -m devrl regenerate` (papermill).
  execute_notebooks: "off"

html:
  use_repository_button: false
  home_page_in_navbar: true

sphinx:
  config:
    html_show_copyright: false
    suppress_warnings: ["mystnb.unknown_mime_type"]
