"""Reading and writing the files of FORMATS.md."""
