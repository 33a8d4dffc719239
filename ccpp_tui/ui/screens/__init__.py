"""The app's dialogs, one file each; each returns its answer through ``dismiss``."""
