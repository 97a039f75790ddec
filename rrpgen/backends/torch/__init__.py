"""The PyTorch back end: ``emit`` writes a pure-Python package of functions over torch tensors."""
