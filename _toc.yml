format: jb-book
root: book/intro
chapters:
  - file: book/scorecard
  - file: notebooks/ch2_gaze
  - file: notebooks/ch3_abcl
  - file: notebooks/ch4_clic
  - file: book/provenance
  - file: book/glossary
