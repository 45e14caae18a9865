# tests: see the README in this folder
