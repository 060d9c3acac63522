"""Scenarios, the comparison harness, metrics, MCAP logging, reports and the ``bondbench`` CLI."""
