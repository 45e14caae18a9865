# pipeline: see the README in this folder
