from critera.cli import main

main()
