"""`python -m demcal`: the command line."""

from demcal.cli import app

app(prog_name="demcal")
