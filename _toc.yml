format: jb-book
root: book/index
parts:
  - caption: Report
    chapters:
      - file: book/summary
      - file: book/paper
  - caption: Experiments
    chapters:
      - file: book/data
      - file: book/models
      - file: book/results
      - file: book/metric
      - file: book/ablations
      - file: book/mapping
  - caption: Conclusions
    chapters:
      - file: book/discussion
      - file: book/reexecute
  - caption: Appendix
    chapters:
      - file: book/labnotebook
