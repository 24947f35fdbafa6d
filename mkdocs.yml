site_name: rrvctl
site_description: Vertical dynamics and active suspension of a road-rail vehicle on an elastic track
repo_name: rrvctl
docs_dir: docs
strict: true
validation:  # broken links and anchors fail the strict build
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
  palette:
    scheme: default

nav:
  - Home: index.md
  - Installation: install.md
  - Tutorial: tutorial.md
  - The model: model.md
  - Assumptions: assumptions.md
  - Validation: validation.md
  - The active suspension: active-suspension.md
  - The engineering design: engineering-design.md
  - Reproducing the paper: reproduce.md
  - Performance: performance.md
  - Command line: cli.md
  - API reference:
      - Overview: api/index.md
      - rrvctl: api/rrvctl.md
      - parameters, presets: api/parameters.md
      - model: api/model.md
      - linear, modal, stability, reduction: api/linear.md
      - frequency, analysis: api/frequency.md
      - excitation: api/excitation.md
      - simulate: api/simulate.md
      - controllers: api/controllers.md
      - actuator, sensors, digital loop: api/digital.md
      - tuning: api/tuning.md
      - executors: api/executors.md
      - reproduce: api/reproduce.md
      - bench: api/bench.md
      - metrics, comfort: api/metrics.md
      - stochastic, ridecost: api/stochastic.md
      - plots, signals, limits, exceptions: api/plots.md

hooks:
  - docs/hooks.py

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - footnotes
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences

extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            extensions:
              - docs/griffe_filled_docstrings.py:FilledDocstrings
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            filters: ["!^_"]
            heading_level: 2

exclude_docs: |
  make_figures.py
  hooks.py
  griffe_filled_docstrings.py
  tutorial_session.py
  figures/numbers.json
  __pycache__/
