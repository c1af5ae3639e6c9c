site_name: verifier
site_description: An exhaustive model checker for oblivious robot gathering on the infinite triangular grid
docs_dir: docs
# Every warning (a link to a missing page or anchor, a docstring mkdocstrings cannot read) fails the build.
strict: true
validation:
  anchors: warn
  unrecognized_links: warn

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
  # docs/benchmarks.md includes bench/results.md as it is (the file bench/run.py writes).
  - pymdownx.snippets:
      base_path: [.]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            # The docstrings' Sphinx roles (:func:`check`) shown as code.
            extensions:
              - docs_ext/sphinx_roles.py:SphinxRoles
            docstring_style: numpy
            # verifier.synthesize's Parameters section ends with a sentence ("The other
            # parameters are those of check"), which the numpy parser reads as a parameter.
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            heading_level: 3
            members_order: source

nav:
  - Home: index.md
  - User guide: guide.md
  - Tutorial: tutorial.md
  - CLI reference: cli.md
  - Python API: api.md
  - Claims and findings: claims.md
  - "Every n: verify prove": proofs.md
  - "The proof for every n": proof.md
  - Performance: performance.md
  - Benchmarks: benchmarks.md
  - The model: model.md
  - Architecture: architecture.md
  - Contributing: contributing.md
  - Specification: spec.md
  - JSON Schemas: schemas.md
