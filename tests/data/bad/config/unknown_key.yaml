knowledge:
  clusters: 4
