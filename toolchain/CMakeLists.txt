# Build-time checks of the firmware rules live here (symbol check). Populated by the foundation work.
