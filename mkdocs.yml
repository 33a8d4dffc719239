site_name: ccpp-tui
site_description: Plan and watch complete-coverage runs of a grid robot from the terminal
docs_dir: docs
site_dir: site

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
  palette:
    - scheme: default
      toggle:
        icon: material/brightness-7
        name: Dark mode
    - scheme: slate
      toggle:
        icon: material/brightness-4
        name: Light mode

markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - pymdownx.superfences

# A page that is not in the nav, a link to a missing page or heading, or an
# absolute link within the site is a warning, and `mkdocs build --strict` fails on it.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

# The sections follow docs/index.md: a new page goes into the section it
# belongs to, here and in the index's list.
nav:
  - Home: index.md
  - Maps and planning:
      - Maps and coordinates: maps.md
      - Importing ROS maps and images: occupancy.md
      - The algorithm: algorithm.md
      - Planning from the command line: plan.md
      - Planners: planners.md
      - Fleets: fleets.md
  - The app:
      - The app and its keys: app.md
  - Robots:
      - Monitoring a robot: monitoring.md
      - The serial protocol: protocol.md
      - The closed loop: closed-loop.md
      - Exporting the path: exporting.md
      - Running it on your robot: robot.md
  - The project:
      - Benchmarks: benchmarks.md
      - Development: development.md
      - What ccpp-tui promises: promises.md
