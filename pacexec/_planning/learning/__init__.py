"""Learning the improvement predictor: the grid of planning problems, the learning run, and
the shipped data set's predictor."""
