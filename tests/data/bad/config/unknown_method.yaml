knowledge:
  method: fastest
