"""Background work: consolidation runs off the request path, one at a time per space."""
