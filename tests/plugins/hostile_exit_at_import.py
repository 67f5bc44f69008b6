"""A plugin module that calls sys.exit while it is imported (issue 10: it made every command exit
silently). Importing it anywhere must cost only this planner, with its error."""

import sys

sys.exit(4)
