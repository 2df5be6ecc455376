site_name: coevo
site_description: Hybrid behaviour co-evolution and structure learning (Farahmand et al., IEEE CEC 2006), reproduced
docs_dir: docs
strict: true
exclude_docs: |
  hooks.py
  *.csv
  *.tex
  data/campaigns/**/*.yaml
  figures/**/*.svg
hooks:
  - docs/hooks.py
extra_css:
  - stylesheets/extra.css
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
  palette:
    - scheme: default
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - autorefs
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_submodules: false
            members_order: source
            merge_init_into_class: true
            scoped_crossrefs: true
            relative_crossrefs: true
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]
            show_if_no_docstring: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Guide:
      - Commands: commands.md
      - Configuration: configuration.md
      - Results: results.md
      - Figures and statistics: figures.md
      - The report: report.md
      - The yardstick (coevo optimum): optimum.md
      - Sweeps on a cluster: cluster.md
  - The method:
      - The method, settled: method.md
      - Beyond the paper: beyond.md
      - Against the alternatives: alternatives.md
      - Campaigns (claims that replicate): campaigns.md
      - Tasks: tasks/index.md
      - Navigation: tasks/navigation.md
      - Adding a task: adding-a-task.md
  - Trust:
      - Reproducibility: reproducibility.md
      - Reliability: reliability.md
      - Performance: performance.md
  - Development:
      - Layout and development: development.md
      - Mutation testing: mutation.md
  - Reference:
      - Command line: reference/commands.md
      - Configuration keys: reference/configuration.md
      - Python API: reference/api.md
