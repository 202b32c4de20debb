# Table of contents of the wtmrc book (Jupyter Book 1): the paper's sections, then what goes beyond it.
format: jb-book
root: book/intro
parts:
  - caption: The paper, reproduced
    chapters:
    - file: book/turbine
      title: Wind turbine specifications
    - file: book/mrc
      title: Model reference control in TS form
    - file: book/lmi
      title: Constraint LMI optimisation
    - file: book/design
      title: Controller design specifications
    - file: book/results
      title: Results
      sections:
        - file: book/results_turbulent
          title: Turbulent wind conditions
        - file: book/results_gust
          title: Wind gusts
        - file: book/results_frt
          title: Fault ride through
        - file: book/results_simultaneous
          title: Simultaneous reference change
    - file: book/discussion
      title: Discussion
    - file: book/conclusion
      title: Conclusion
  - caption: Beyond the paper
    chapters:
    - file: book/frt_electrical
      title: The fault ride through with an electrical model
    - file: book/comparison
      title: Comparison with a gain-scheduled PI baseline
    - file: book/iea15mw
      title: The same controller on the IEA 15 MW
    - file: book/measured
      title: On measured signals
    - file: book/rosco
      title: Against NREL's ROSCO
    - file: book/whole_region
      title: The TS model from cut-in to cut-out
    - file: book/openfast
      title: Tower and blades
  - caption: Reference
    chapters:
    - file: book/references
      title: References
    - file: book/api
      title: API reference
      sections:
        - file: book/api/plant
        - file: book/api/design
        - file: book/api/control
        - file: book/api/measure
        - file: book/api/export
        - file: book/api/sim
        - file: book/api/study
        - file: book/api/report
        - file: book/api/exceptions
