"""The work layer: reading rigs into one tidy table, extracting protocol points, fitting, scoring."""
