"""Hiding planning behind acting (docs/model.md, section 7): the sliced first cycle, sliced
refinement cycles, the coarse pass and the preparation of the next episode."""
