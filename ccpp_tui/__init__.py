"""ccpp-tui: plan and watch complete-coverage runs of a grid robot in the terminal."""

__version__ = "0.1.0"
