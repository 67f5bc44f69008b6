"""Report figures: each module builds `matplotlib.figure.Figure` objects (no pyplot state)."""
