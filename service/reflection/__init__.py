"""Hypothesis drafters: given a cluster of experiences, propose typed, testable rules."""
