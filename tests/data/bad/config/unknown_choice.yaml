knowledge:
  scaling: log
