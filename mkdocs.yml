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
  - Set-up and commands: setup.md
  - Trust the law:
      - What the derivation found: derivation.md
      - Reproducing the paper: reproduction.md
  - Tune for your robot:
      - Tuning guide: tuning.md
      - "Walk-through: a small robot": walkthrough.md
      - "Walk-through: a skid-steer on a slope": walkthrough-slope.md
  - Firmware:
      - Use in your firmware: firmware.md
      - Microcontroller targets: targets.md
  - Beyond the paper's model:
      - On a physics engine: physics.md
      - Recovery, traction, wheel drive: traction.md
  - Reference:
      - Timings: timings.md
      - Project layout: layout.md
      - Scenario file: reference/scenario.md
      - Gains file: reference/gains.md
      - Requirements file: reference/requirements.md
      - Campaign spec: reference/campaign.md
      - API reference: api.md
