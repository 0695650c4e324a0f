"""Embedders: ``hashing`` (scikit-learn, no model, the default) and ``minilm`` (optional)."""
