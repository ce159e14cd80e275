from rocs.cli import main

main()
