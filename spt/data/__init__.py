"""Floor 1, data: maps and their generators (navigation, manipulation C-space, mazes), the true distances (labels),
the generated splits on disk (datasets), rendered first-person views (observations, through a simulator in sim/),
and the maps' symmetries (augment). Nothing here knows about models or training."""
