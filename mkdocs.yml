site_name: antislip-smc
site_description: From paper to firmware, every step checked — a toolkit for the soft-switching antislip sliding-mode tracker
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
nav:
  - Home: index.md
  - "Walk-through: a skid-steer on a slope": walkthrough-slope.md
  - API reference: api.md
