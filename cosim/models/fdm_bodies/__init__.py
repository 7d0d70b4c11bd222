"""FDM sleepers and subgrade blocks (the standalone :mod:`fdm` package) as participants."""
