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
    - file: book/comparison
      title: Comparison with a gain-scheduled PI baseline
    - file: book/iea15mw
      title: The same controller on the IEA 15 MW
    - file: book/measured
      title: On measured signals
  - caption: Reference
    chapters:
    - file: book/references
      title: References
    - file: book/api
      title: API reference
      sections:
        - file: book/api/turbine
        - file: book/api/turbines
        - file: book/api/models
        - file: book/api/ts
        - file: book/api/mrc
        - file: book/api/pdc
        - file: book/api/lmi
        - file: book/api/region
        - file: book/api/scaling
        - file: book/api/synthesis
        - file: book/api/verification
        - file: book/api/design
        - file: book/api/design_rules
        - file: book/api/cache
        - file: book/api/wind
        - file: book/api/sim
        - file: book/api/scenarios
        - file: book/api/evaluation
        - file: book/api/baseline
        - file: book/api/metrics
        - file: book/api/montecarlo
        - file: book/api/runlog
        - file: book/api/cluster
        - file: book/api/sensors
        - file: book/api/estimation
        - file: book/api/measured
        - file: book/api/speed_filter
        - file: book/api/tables
        - file: book/api/exceptions
        - file: book/api/studies
        - file: book/api/figures
        - file: book/api/diagram
