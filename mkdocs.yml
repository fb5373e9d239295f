# The documentation site: `mkdocs build --strict` (scripts/test.sh runs it), `mkdocs serve` to
# browse it. Needs the docs extra: pip install '.[docs]'. The CLI and configuration references
# and the benchmark pages are generated at build time by docs/hooks/generate.py.
site_name: pedtrack
site_description: Pedestrian tracking by exact JIPDA and correspondence embeddings
docs_dir: docs
site_dir: build/site
exclude_docs: |
  hooks/
hooks:
  - docs/hooks/generate.py

theme:
  name: material
  font: false            # no web fonts: the site builds and reads offline
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          # The package's sources; the compiled module _core is read from its stub _core.pyi.
          paths: [python]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_symbol_type_heading: true
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            filters: ["!^_"]

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details

validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

nav:
  - Home: index.md
  - Concepts:
      - concepts/index.md
      - JIPDA: concepts/jipda.md
      - Existence: concepts/existence.md
      - The score as evidence: concepts/score.md
      - Learned rates: concepts/learned-rates.md
      - Occlusion: concepts/occlusion.md
      - Ground plane: concepts/ground-plane.md
  - Guides:
      - Your own detections: guides/own-detections.md
      - Video: guides/video.md
      - Ground plane: guides/ground-plane.md
      - Many streams and Ray: guides/streams.md
      - Embedding the C++ library: guides/cpp.md
      - Integrations: guides/integrations.md
      - Torch models: models.md
      - Beyond the paper: beyond_the_paper.md
  - Reference:
      - Python API: reference/python.md
      - Command line: reference/cli.md
      - Configuration: reference/config.md
  - Benchmarks:
      - benchmarks/index.md
      - Default against peers: benchmarks/results/default_vs_peers.md
      - Leave-one-sequence-out: benchmarks/results/loso_default.md
      - Clutter map: benchmarks/results/loso_clutter_map.md
      - Learned coasting: benchmarks/results/learned_coasting.md
      - Ground against image plane: benchmarks/results/ground_plane.md
      - Foot-point noise: benchmarks/results/foot_point_noise.md
      - Many cameras: benchmarks/results/multiview_pets.md
      - MOT15 per sequence: benchmarks/results/mot15.md
      - MOT15 tuning: benchmarks/results/tune_mot15.md
      - Ground plane probes: benchmarks/results/ground_plane_pets_probes.md
      - Throughput and crowds: benchmarks/results/tables.md
      - Embedding results: embedding_results.md
  - Limits and guarantees: limits.md
  - Architecture: architecture.md
  - Scaling design: scaling.md
  - Contributing: contributing.md
  - Changes: changelog.md
