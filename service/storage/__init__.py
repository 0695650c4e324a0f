"""Files kept beside the database: keyframe images."""
