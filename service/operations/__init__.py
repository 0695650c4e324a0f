"""Application services: each use case fetches through repositories, asks the loop, stores.

They take a session and only flush; the caller's unit of work commits.
"""
