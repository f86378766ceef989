"""Symbolic layer: every formula derived from the exponential series, every claim checked."""
