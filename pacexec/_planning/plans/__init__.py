"""Plan trees of docs/model.md, section 2: the forest of an episode's candidates, its kernel,
expansion, backup, rows, the exported tree, and the plain recursive reference."""
