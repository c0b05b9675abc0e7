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
  # MathJax served from the built book (_static/mathjax), not a CDN: the pages
  # typeset their formulas without network.
  extra_extensions: ["sphinx-mathjax-offline"]
  config:
    # Markdown outputs (the thesis' captions) parsed as MyST, so their $…$ is math.
    nb_render_markdown_format: myst
    html_show_copyright: false
    suppress_warnings: ["mystnb.unknown_mime_type"]
