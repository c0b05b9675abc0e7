format: jb-book
root: book/intro
chapters:
  - file: notebooks/ch4_clic
