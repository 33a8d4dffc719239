"""The Textual app: the app and its modes, screens (dialogs) and widgets."""
