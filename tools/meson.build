# Command-line programs.  Each tool lives in its own subdirectory.
