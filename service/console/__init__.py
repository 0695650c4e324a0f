"""The operator console: static files served at /console, talking to the public REST API."""
