"""`python -m trustcli`: the same as the `trust` command."""

from trustcli.cli import main

if __name__ == "__main__":
    main()
