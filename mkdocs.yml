site_name: afsmc
site_description: Robust task-space controllers for robot arms in MuJoCo, logged for Foxglove and validated against an independent model
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
  font: false  # no Google Fonts: the site builds and reads offline
  palette:
    scheme: default
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            members_order: source
            show_signature_annotations: true
            separate_signature: true
hooks:
  - docs/hooks.py
exclude_docs: |
  hooks.py
  data/
markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
not_in_nav: |
  examples/
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Scenarios: scenarios.md
  - Laws: laws.md
  - A law of your own: custom_law.md
  - Arms: arms.md
  - Pose task: pose.md
  - Logs and Foxglove: foxglove.md
  - Validation: validation.md
  - Sweeps and studies: sweeps.md
  - The paper:
      - Reading notes and open choices: paper.md
      - The reproduction: reproduction.md
  - Performance: performance.md
  - Architecture: architecture.md
  - Development:
      - Tests and tools: development.md
      - Mutation testing: mutation.md
  - API reference: api.md
