# cuda: see the README in this folder
