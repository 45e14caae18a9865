# media: see the README in this folder
