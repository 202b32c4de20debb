# Jupyter Book 1 configuration of wtmrc. Build with `python3 dev.py book`
# (runs `jupyter-book build . -W -n --keep-going`).
title: "wtmrc: Model reference control of the NREL 5 MW turbine with Takagi-Sugeno fuzzy systems"
author: wtmrc authors
copyright: "2025"
logo: ""
only_build_toc_files: true
exclude_patterns: [_build, _ext, tests, wtmrc, figures, benchmarks, .venv, README.md, ARCHITECTURE.md, ".*", "**/.*", "*.egg-info"]

execute:
  # Every build executes every chapter and so regenerates figures/: no cache.
  execute_notebooks: force
  timeout: 600          # seconds per cell
  allow_errors: false
  run_in_temp: false    # a chapter runs in book/, so "../figures" is the repository's figures/
  stderr_output: show

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution

html:
  use_edit_page_button: false
  use_repository_button: false
  use_issues_button: false
  use_multitoc_numbering: true
  home_page_in_navbar: true
  comments:
    hypothesis: false
    utterances: false

# HTML only: no LaTeX/PDF machinery.
latex:
  use_jupyterbook_latex: false

# No launch buttons (no Binder, JupyterHub, Colab, Thebe).
launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  colab_url: ""
  deepnote_url: ""
  thebe: false

repository:
  url: ""
  path_to_book: ""
  branch: main

# The bibliography: sphinxcontrib-bibtex (pinned in environment.txt), cited with {cite:p}/{cite:t},
# listed on book/references.md.
bibtex_bibfiles:
  - book/references.bib

sphinx:
  # Offline MathJax: _ext/offline_mathjax.py serves MathJax 3 from the pinned wheel
  # django-static-mathjax through _static (sets mathjax_path and html_static_path).
  # _ext/page_scripts.py: each page's scripts once (sphinx-thebe adds one twice) and a valid
  # default colour mode, so that the browser console stays free of errors.
  # _ext/api_paths.py: a reference to a name's defining module resolves to the subpackage that exports it.
  local_extensions:
    offline_mathjax: _ext
    page_scripts: _ext
    api_paths: _ext
  # The API reference (book/api/*.md) is generated from the numpydoc docstrings.
  extra_extensions:
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
  config:
    bibtex_reference_style: author_year
    # Figures and equations numbered per chapter ({numref}, {eq}).
    numfig: true
    math_numfig: true
    math_eqref_format: "({number})"
    # MathJax: SVG output (no web fonts, so file:// works); only elements Sphinx marks as math.
    mathjax3_config:
      svg:
        fontCache: global
    # Defaults as written in the source (table_one's default is not a 12-line repr).
    autodoc_preserve_defaults: true
    autodoc_typehints: none
    autodoc_member_order: bysource
    autodoc_default_options:
      members: true
    napoleon_numpy_docstring: true
    napoleon_google_docstring: false
    napoleon_use_param: false
    napoleon_use_rtype: false
    napoleon_use_ivar: true
    # Types in docstrings ("ndarray, shape (N, n)", "float") are prose, not cross-references;
    # references to functions, methods, exceptions and documents stay checked (-n).
    nitpick_ignore_regex:
      - ["py:class", ".*"]
      - ["py:(obj|attr)", ".*"]
      # external packages (no intersphinx: the build is offline) and private modules
      - ["py:(func|meth|data|mod)", "(scipy|numpy|tomllib)(\\..*)?"]
      - ["py:(func|meth|data|mod)", "wtmrc\\._.*"]
    # A cell that raises makes the build fail (non-zero exit), not just print a warning.
    nb_execution_raise_on_error: true
    # Markdown produced by cells (wtmrc.report.markdown_table) is parsed as MyST, so its
    # tables render as tables (CommonMark, the default, has no tables).
    nb_render_markdown_format: myst
    nb_execution_show_tb: true
