site_name: harp_nlp
site_description: Payload capacity of a tendon-stiffened HARP snake robot, exactly and fast
repo_name: harp_nlp
docs_dir: docs
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
  nav:
    not_found: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.suggest

hooks:
  - docs/hooks.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_root_heading: true
            show_root_full_path: false
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 3
            merge_init_into_class: true

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.details

exclude_docs: |
  hooks.py

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - Solving, and the four solvers: guide/solving.md
      - A designer's studies: guide/designer-studies.md
      - Planning: guide/planning.md
      - Payload under uncertainty: guide/uncertainty.md
      - Design studies on Dask: guide/studies-dask.md
      - Measurements and calibration: guide/calibration.md
      - Tendon friction: guide/tendon-friction.md
      - Loads and contacts along the body: guide/loads-and-contacts.md
      - "The whole HARP: inner snake, gait and both locked": guide/harp.md
      - Problem files: guide/problem-files.md
      - Python API tour: guide/python-api.md
      - Reading the JSON output: guide/json.md
      - From C and C++: guide/c-library.md
      - The viewer: guide/viewer.md
  - The model: model.md
  - The paper reproduced: paper.md
  - Reference:
      - Command line: reference/cli.md
      - Problem-file schema: reference/problem-file.md
      - Limits: reference/limits.md
      - JSON output schemas: reference/json-schemas.md
      - Python API: reference/api.md
      - Deprecated names: reference/deprecated.md
  - Performance: performance.md
  - Gallery: gallery/index.md
  - Development:
      - Contributing: contributing.md
      - Changelog: changelog.md
