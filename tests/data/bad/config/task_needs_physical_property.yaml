substitution:
  tasks: {serve: {needs: [flatness]}}
