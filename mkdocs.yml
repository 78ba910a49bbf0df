site_name: nspmr
site_description: NSPMR and the Bug family, local planners for mobile robots in unknown 2D worlds
repo_name: nspmr
docs_dir: docs
strict: true
exclude_docs: |
  _hooks/

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
  palette:
    - scheme: default
      primary: indigo

hooks:
  - docs/_hooks/nspmr_docs.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            # numpydoc docstrings; their Sphinx roles become cross-references (the extension)
            docstring_style: numpy
            extensions:
              - docs/_hooks/griffe_roles.py:SphinxRoles
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_symbol_type_heading: true
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            merge_init_into_class: true
            heading_level: 3
            members_order: source

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

validation:
  links:
    absolute_links: info
    unrecognized_links: warn
    anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Planners:
      - planners/index.md
      - The Bug family, read at length: planners/bug-family.md
  - Results:
      - The paper re-run: paper.md
      - Traps: traps.md
      - Maps nobody tuned for: maps.md
      - NSPMR with memory (nspmr-m): nspmr-m.md
      - Moving obstacles: dynamic.md
      - Noise and drift: noise-and-drift.md
      - Benchmarks: benchmarks.md
      - Release 0.3, measured: release-0.3.md
      - Release 0.2, measured: release-0.2.md
      - Result tables:
          - results/reproduce.md
          - results/paper.md
          - results/paper-pivot.md
          - results/traps.md
          - results/traps-pivot.md
          - results/movingai.md
          - results/movingai-pivot.md
          - results/indoor.md
          - results/indoor-pivot.md
          - results/dynamic.md
          - results/dynamic-pivot.md
          - results/same-sensor.md
          - results/same-sensor-pivot.md
          - The noise study: noise.md
          - nspmr-m at release 0.1: results/nspmr-m-0.1.md
          - Performance at release 0.1: results/performance-0.1.md
  - Using it:
      - Scenario and map formats: formats.md
      - Command line: cli.md
      - Python API: api.md
      - Gymnasium environment: gym.md
      - Stored runs, the HTML report, a robot body: viewer.md
      - Examples: examples.md
      - The reference optimum: optimum.md
      - Statuses: statuses.md
      - Bad input: bad-input.md
      - Plugins: plugins.md
  - Inside:
      - Architecture: architecture.md
      - Search core: search.md
      - Performance: performance.md
      - Tests: tests.md
