"""PhysMem: a test-time memory service for embodied physical reasoning."""

__version__ = "0.1.0"
