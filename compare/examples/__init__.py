"""Runnable examples of using bondbench from Python (``python -m bondbench.compare.examples.<name>``)."""
