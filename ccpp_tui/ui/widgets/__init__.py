"""The app's widgets, one file each: the map view, its legend, and the panels."""
