"""Headless commands and the app launcher, one module each (``add_arguments``, ``run``)."""
