# The documentation site: `make docs` (its own .venv-docs from environment/docs-requirements.txt;
# docs/generate.py first, then `mkdocs build --strict -d site`, offline).
site_name: intent
site_description: Self-supervised prediction of the intention to interact with a service robot
  (a reproducible study of Abbate et al., 2023)
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  generate.py
  __pycache__/

theme:
  name: material
  font: false                  # no web fonts: the site builds and reads offline
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy

plugins:
  - search
  - offline                    # mkdocs-material: a site that works from the file system
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]           # griffe reads intent/ from the source: nothing is imported
          options:
            docstring_style: numpy
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_root_heading: true
            show_root_full_path: true
            show_source: false
            members_order: source
            filters: ["!^_"]
            heading_level: 2

markdown_extensions:
  - admonition
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight
  - tables
  - toc:
      permalink: true

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - Your data: guide/data.md
      - Places: guide/places.md
      - The pipeline: guide/pipeline.md
      - Training: guide/training.md
      - On the robot: guide/online.md
  - The study:
      - The protocol: study/protocol.md
      - Claims and controls: study/claims.md
      - Anticipation: study/anticipation.md
      - The reports: study/reports.md
      - The simulator's assumptions: study/simulator.md
      - The real data: study/real-data.md
  - Results: results.md
  - Reproducibility: reproducibility.md
  - Development: development.md
  - Benchmarks: benchmarks.md
  - API reference:
      - api/index.md
      - Data: api/data.md
      - Models: api/models.md
      - Evaluation: api/evaluate.md
      - Online: api/online.md
      - Simulator: api/simulate.md
      - Study: api/study.md
      - Reports: api/report.md
      - Infrastructure: api/infrastructure.md
