"""The app's modes: Edit, Plan and Monitor, and what the map screen's modes share (:mod:`.base`)."""
