"""What the map view draws, apart from the widgets: the trail of a path, the colours and glyphs
of cells (:mod:`.look`), pictures of cells (:mod:`.picture`) and the zoomed-out overview."""
