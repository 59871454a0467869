"""Layer 5, the edges: scenario files, simulated missions wired from them, the trace (one event
sink), plots, sweeps and the command line."""
