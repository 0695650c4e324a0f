"""The scientific memory loop: pure functions over plain data.

Nothing here knows about HTTP or the database. Services fetch, the loop decides, services store.
"""
