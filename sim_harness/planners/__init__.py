"""Planners: the oracle, the frozen `prior` policy, and an OpenAI-compatible model."""
